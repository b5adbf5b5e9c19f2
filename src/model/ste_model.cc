#include "ste/model/ste_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

#include "ste/model/effect.h"
#include "ste/model/effect_residuals.h"
#include "ste/model/state_prior_normaliser.h"
#include "ste/units.h"

namespace ste::model {
namespace {

using physics::IsaAtmosphere;

// Fuel burned since the first step [kg]: the ICAO climb-out flow (85 % of rated
// thrust at sea level) scaled by the ratio of available climb thrust to 85 % of
// rated thrust, integrated with the trapezoidal rule on the observed states.
// `level` is the thrust level's (prior) mean: the flow follows the thrust.
std::vector<double> FuelBurned(const aircraft::AircraftSpec& ac, const AeroContext& ctx,
                               const trajectory::FlightSeries& f, bool enabled, double level) {
  std::vector<double> burned(f.size(), 0.0);
  const double ff_ref = ac.engine.fuel_flow_climb_kg_s;
  if (!enabled || ff_ref <= 0) return burned;
  const double f85 = 0.85 * ac.engine.max_thrust_N * ac.n_engines;
  const bool idle = ctx.regime == ThrustRegime::kIdle;
  auto flow = [&](size_t t) {
    const double thrust = idle ? ctx.thrust.DescentIdle(f.tas_mps[t], f.altitude_m[t], 0.0)
                               : ctx.thrust.Climb(f.tas_mps[t], f.altitude_m[t], f.vs_mps[t], 0.0);
    return ac.n_engines * ff_ref * level * thrust / f85;
  };
  for (size_t t = 1; t < f.size(); ++t) burned[t] = burned[t - 1] + 0.5 * (flow(t - 1) + flow(t)) * f.dt_s;
  return burned;
}

// Fuel burned since the first step [kg], from the recorder's fuel flow.
std::vector<double> RecordedBurned(const trajectory::FlightSeries& f) {
  std::vector<double> burned(f.size());
  for (size_t t = 0; t < f.size(); ++t) burned[t] = f.fuel_used_obs_kg[t] - f.fuel_used_obs_kg.front();
  return burned;
}

}  // namespace

double WindAcceleration(const trajectory::FlightSeries& f, size_t t) {
  return t < f.wind_accel_mps2.size() && std::isfinite(f.wind_accel_mps2[t]) ? f.wind_accel_mps2[t] : 0.0;
}

double RollLoadFactor(const trajectory::FlightSeries& f, size_t t) {
  return t < f.load_factor.size() && std::isfinite(f.load_factor[t]) ? f.load_factor[t] : 1.0;
}

namespace {

std::vector<double> Temperatures(const trajectory::FlightSeries& f, double dT_K) {
  std::vector<double> tau(f.size());
  for (size_t t = 0; t < f.size(); ++t) {
    const bool has_obs = !f.temperature_obs_K.empty() && std::isfinite(f.temperature_obs_K[t]);
    tau[t] = has_obs ? f.temperature_obs_K[t] : IsaAtmosphere::Temperature(f.altitude_m[t], dT_K);
  }
  return tau;
}

void CheckFlight(const SteModel& m, const trajectory::FlightSeries& f) {
  const ThrustRegime regime = RegimeOf(f);  // throws for a phase without a thrust model
  if (regime == ThrustRegime::kIdle && m.options.kind != ModelKind::kKinematic)
    throw std::invalid_argument("BuildSteModel: the " + std::string(trajectory::ToString(f.phase)) + " of '" + f.file +
                                "' needs the kinematic model (the paper's model has climbs only)");
  if (regime == ThrustRegime::kIdle && m.options.effects.any())
    throw std::invalid_argument("BuildSteModel: candidate effects are defined on climbs; the " +
                                std::string(trajectory::ToString(f.phase)) + " of '" + f.file + "' is a descent");
  if (!f.wind_accel_mps2.empty() && f.wind_accel_mps2.size() != f.size())
    throw std::invalid_argument("BuildSteModel: inconsistent wind-shear series length in '" + f.file + "'");
  if (!f.load_factor.empty() && f.load_factor.size() != f.size())
    throw std::invalid_argument("BuildSteModel: inconsistent load-factor series length in '" + f.file + "'");
  const size_t n = f.size();
  if (n < 3) throw std::invalid_argument("BuildSteModel: flight '" + f.file + "' has fewer than 3 steps");
  for (const auto* v : {&f.altitude_m, &f.tas_mps, &f.accel_mps2, &f.vs_mps, &f.gamma_rad})
    if (v->size() != n) throw std::invalid_argument("BuildSteModel: inconsistent series lengths in '" + f.file + "'");
  if (!(f.dt_s > 0)) throw std::invalid_argument("BuildSteModel: non-positive time step in '" + f.file + "'");
}

void AddPolarBlock(SteModel& m) {
  const ModelOptions& o = m.options;
  const double e_start = o.e_prior_flat() ? 0.5 * (o.e_min + o.e_max) : o.e_prior_mean;
  m.polar_block = m.program.AddBlock("polar", {o.cd0_prior_mean, e_start});
  // C_D0 > 0 physically; e lies within [e_min, e_max] (the paper's eq. 17 is flat inside them).
  m.program.SetBounds(m.polar_block, 0, 0.0, std::numeric_limits<double>::infinity());
  m.program.SetBounds(m.polar_block, 1, o.e_min, o.e_max);
  // C_D0 ~ Normal(mu, sigma), e ~ Normal truncated by the bounds; sd 0 leaves e flat. The
  // truncation's normaliser is a constant: it changes neither the MAP nor the draws.
  const double mean[2] = {o.cd0_prior_mean, o.e_prior_mean}, sd[2] = {o.cd0_prior_sd, o.e_prior_sd};
  m.program.AddTerm(NormalPrior<2>::Create(mean, sd), {m.polar_block}, ResidualTerm::kPrior);
}

// The name of a flight's block, or of one of its steps: "mass.3", "state.3.17",
// with flights and steps counted from 1 as in every output (the draws'
// mass_flight.<n>, summary.json's flights[].index).
std::string BlockName(const char* what, int flight, size_t step = SIZE_MAX) {
  std::string name = std::string(what) + "." + std::to_string(flight + 1);
  if (step != SIZE_MAX) name += "." + std::to_string(step + 1);
  return name;
}

// An effect's block with its prior on each element and its bounds (none
// when both are infinite); started at the prior mean.
int AddEffectBlock(SteModel& m, const std::string& name, const EffectBlock& spec, int flight) {
  const EffectPrior& p = spec.prior;
  const int b = m.program.AddBlock(name, std::vector<double>(spec.size, p.mean));
  for (int i = 0; i < spec.size; ++i)
    if (std::isfinite(p.lower) || std::isfinite(p.upper)) m.program.SetBounds(b, i, p.lower, p.upper);
  const std::vector<double> mu(spec.size, p.mean), sigma(spec.size, p.sd);
  ceres::CostFunction* prior = nullptr;
  switch (spec.size) {
    case 1: prior = NormalPrior<1>::Create(mu.data(), sigma.data()); break;
    case 2: prior = NormalPrior<2>::Create(mu.data(), sigma.data()); break;
    case 3: prior = NormalPrior<3>::Create(mu.data(), sigma.data()); break;
    case 4: prior = NormalPrior<4>::Create(mu.data(), sigma.data()); break;
    default: throw std::logic_error("AddEffectBlock: an effect block of more than 4 elements");
  }
  m.program.AddTerm(prior, {b}, ResidualTerm::kPrior, flight, -1);
  return b;
}

// The shared blocks of the active effects that extend the model, in registry order.
void AddSharedEffectBlocks(SteModel& m) {
  for (EffectId id : m.options.effects.active) {
    std::vector<int>& blocks = m.shared_effect_blocks.emplace_back();
    if (!id->extends_the_model()) continue;
    for (const EffectBlock& spec : id->blocks())
      if (!spec.per_flight) blocks.push_back(AddEffectBlock(m, spec.prior.name, spec, -1));
  }
}

// A sampled level (T = level x a thrust model): a shared block within its
// bounds and its log-normal prior, log level ~ Normal(log mean, log_sd).
int AddLevelBlock(SteModel& m, const std::string& name, double mean, double log_sd, double lower, double upper) {
  const int b = m.program.AddBlock(name, {mean});
  m.program.SetBounds(b, 0, lower, upper);
  m.program.AddTerm(LogNormalPrior::Create(std::log(mean), log_sd), {b}, ResidualTerm::kPrior, -1, -1);
  return b;
}

// The thrust level f: a shared block with its log-normal prior when sampled,
// else the fixed factor of the context.
void AddThrustLevel(SteModel& m) {
  const ThrustLevel f = m.options.EffectiveThrustLevel();
  const bool any_climb = std::any_of(m.flights.begin(), m.flights.end(), [](const trajectory::FlightSeries& s) {
    return RegimeOf(s) == ThrustRegime::kMaxClimb;
  });
  if (!f.sampled() || !any_climb) {  // descents alone say nothing of the climb thrust
    m.context.thrust_scale = f.mean;
    return;
  }
  m.thrust_level_block = AddLevelBlock(m, "thrust_level", f.mean, f.log_sd, f.lower, f.upper);
}

int AddMassBlock(SteModel& m, const std::string& name, int flight, int step) {
  const aircraft::MassPrior p = m.aircraft.mass_prior();
  const int b = m.program.AddBlock(name, {p.mean_kg});
  m.program.SetBounds(b, 0, p.lower_kg, p.upper_kg);
  if (flight >= 0 && step < 0 && m.layout[flight].tie_to >= 0) return b;  // its prior is the tie (AddMassTies)
  const double mean[1] = {p.mean_kg}, sd[1] = {p.sd_kg};
  m.program.AddTerm(NormalPrior<1>::Create(mean, sd), {b}, ResidualTerm::kPrior, flight, step);
  return b;
}

// The recorded mass of each flight that has one, as a Normal term on its
// mass block (kPrior: a term of its own block only, so the sampler's fused
// gradient takes it through the generic path like the mass prior), and the
// block's start value there. Added after the trajectory prior's normaliser,
// which is tabulated from the flight's trajectory terms alone.
void AddRecordedMassTerms(SteModel& m) {
  const aircraft::MassPrior p = m.aircraft.mass_prior();
  for (size_t fi = 0; fi < m.flights.size(); ++fi) {
    const int f = static_cast<int>(fi), b = m.layout[fi].mass_block;
    const double m_rec = RecordedStartMass(m, f);
    if (b < 0 || !std::isfinite(m_rec)) continue;
    const double mean[1] = {m_rec}, sd[1] = {m.options.recorded_mass_rel_sd * m_rec};
    m.program.AddTerm(NormalPrior<1>::Create(mean, sd), {b}, ResidualTerm::kPrior, f, -1);
    m.program.mutable_initial()[m.program.block(b).offset] = std::clamp(m_rec, p.lower_kg, p.upper_kg);
  }
}

void BuildPaperFlight(SteModel& m, int fi) {
  const trajectory::FlightSeries& f = m.flights[fi];
  const ModelOptions& o = m.options;
  FlightLayout& lay = m.layout[fi];
  const double sig[6] = {o.sigma_v_mps, o.sigma_a_mps2, o.sigma_vs_mps, o.sigma_tau_K, o.sigma_h_m,
                         o.sigma_gamma_deg * units::kDeg_rad};
  if (o.mass_model != MassModel::kPerStep) lay.mass_block = AddMassBlock(m, BlockName("mass", fi), fi, -1);
  const bool delta = o.paper_delta_states;
  for (size_t t = 0; t < f.size(); ++t) {
    const double obs[6] = {f.tas_mps[t], f.accel_mps2[t], f.vs_mps[t], lay.tau_K[t], f.altitude_m[t], f.gamma_rad[t]};
    const int sb = m.program.AddBlock(BlockName("state", fi, t),
                                      std::vector<double>(obs, obs + 6));
    lay.state_blocks.push_back(sb);
    if (delta) {
      // Element 1 is z ~ N(0, 1): the Delta C_D likelihood itself.
      const double mean[6] = {obs[0], 0.0, obs[2], obs[3], obs[4], obs[5]};
      const double sd[6] = {sig[0], 1.0, sig[2], sig[3], sig[4], sig[5]};
      m.program.mutable_initial()[m.program.block(sb).offset + 1] = 0.0;
      m.program.AddTerm(NormalPrior<6>::Create(mean, sd), {sb}, ResidualTerm::kObservation, fi, static_cast<int>(t),
                        ResidualTerm::kPaperState);
    } else {
      m.program.AddTerm(NormalPrior<6>::Create(obs, sig), {sb}, ResidualTerm::kObservation, fi, static_cast<int>(t),
                        ResidualTerm::kPaperState);
    }
    int mass_b = lay.mass_block;
    if (o.mass_model == MassModel::kPerStep) {
      mass_b = AddMassBlock(m, BlockName("mass", fi, t), fi, static_cast<int>(t));
      lay.step_mass_blocks.push_back(mass_b);
    } else if (o.mass_model == MassModel::kTied) {
      const aircraft::MassPrior p = m.aircraft.mass_prior();
      mass_b = m.program.AddBlock(BlockName("mass", fi, t), {p.mean_kg - lay.burned_kg[t]});
      m.program.SetBounds(mass_b, 0, p.lower_kg, p.upper_kg);
      m.program.AddTerm(TiedMassResidual::Create(lay.burned_kg[t], o.mass_within_sd_kg), {lay.mass_block, mass_b},
                        ResidualTerm::kPrior, fi, static_cast<int>(t));
      lay.step_mass_blocks.push_back(mass_b);
    }
    // kPerFlight in the paper's state model: the step mass is m_f itself (no
    // fuel term, the paper has none); the fuel burn enters only the kinematic model.
    lay.drag_terms.push_back(static_cast<int>(m.program.terms().size()));
    if (delta) {
      m.program.AddTerm(PaperDeltaAcceleration::Create(m.context, o.sigma_cd, obs[1], o.sigma_a_mps2),
                        {m.polar_block, mass_b, sb}, ResidualTerm::kDragCoefficient, fi, static_cast<int>(t));
      m.program.AddTerm(PaperDeltaLogJacobian::Create(m.aircraft.wing_area_m2), {mass_b, sb}, ResidualTerm::kLogTerm,
                        fi, static_cast<int>(t));
    } else {
      m.program.AddTerm(PaperDragResidual::Create(m.context, o.sigma_cd), {m.polar_block, mass_b, sb},
                        ResidualTerm::kDragCoefficient, fi, static_cast<int>(t));
    }
  }
}

// The Delta C_D term of kinematic step t of flight fi as the model fits it:
// its blocks ({cd0, e}, the mass, {h, V} at t-1, t, t+1, then one per effect
// slot), slots and data. The builder makes the term from it and Steps()
// evaluates the step from it, so the two cannot drift apart. At a flight's
// ends (no term) the neighbouring blocks are clamped to the flight.
struct KinematicDragTerm {
  std::vector<int> blocks;
  std::vector<int> effect_block_sizes;  // of blocks[5...]
  EffectStepHooks hooks;
  KinematicStepData data;
};

// Idle descents: a context of their own and, when sampled, the idle level's
// block with its log-normal prior.
void AddIdleLevel(SteModel& m) {
  m.idle_context = m.context;
  m.idle_context.regime = ThrustRegime::kIdle;
  m.idle_context.thrust_scale = 1.0;
  if (!m.has_idle_descent()) return;
  const IdleThrustLevel& f = m.options.idle_thrust;
  if (!f.sampled()) {
    m.idle_context.thrust_scale = f.mean;
    return;
  }
  m.idle_level_block = AddLevelBlock(m, "idle_thrust_level", f.mean, f.log_sd, f.lower, f.upper);
}

// Series of one whole flight in time order: each later one is tied to the one
// before it (FlightLayout::tie_to). Its burn is set once both are built.
void FindMassTies(SteModel& m) {
  std::map<std::string, int> last;  // flight_key -> latest series so far
  std::vector<int> order(m.flights.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return m.flights[a].t0_epoch_s < m.flights[b].t0_epoch_s; });
  for (int f : order) {
    const std::string& key = m.flights[f].flight_key;
    if (key.empty()) continue;
    const auto it = last.find(key);
    if (it != last.end()) m.layout[f].tie_to = it->second;
    last[key] = f;
  }
}

// The ties' terms: m_next ~ Normal(m_prev - B, sd_B) (ModelOptions::segment_burn).
void AddMassTies(SteModel& m) {
  const ModelOptions& o = m.options;
  const double max_ld = 0.5 * std::sqrt(M_PI * m.aircraft.aspect_ratio * o.e_prior_mean / o.cd0_prior_mean);
  const double gap_flow = kGapTsfc_kg_per_Ns * m.aircraft.mass_prior().mean_kg * physics::kG0_mps2 /
                          (kBestRangeLiftToDragFraction * max_ld);
  for (size_t fi = 0; fi < m.flights.size(); ++fi) {
    FlightLayout& lay = m.layout[fi];
    if (lay.tie_to < 0) continue;
    const trajectory::FlightSeries &prev = m.flights[lay.tie_to], &cur = m.flights[fi];
    const FlightLayout& pl = m.layout[lay.tie_to];
    const double prev_end = prev.t0_epoch_s + (prev.time_s.empty() ? 0.0 : prev.time_s.back());
    const double gap_s = std::max(0.0, cur.t0_epoch_s - prev_end);
    lay.tie_burn_recorded = o.fuel_burn && trajectory::HasRecordedFuel(prev) && trajectory::HasRecordedFuel(cur);
    if (lay.tie_burn_recorded) {
      lay.tie_burn_kg = std::max(0.0, cur.fuel_used_obs_kg.front() - prev.fuel_used_obs_kg.front());
      lay.tie_burn_sd_kg = std::max(o.recorded_burn.rel_sd * lay.tie_burn_kg, o.recorded_burn.min_sd_kg);
    } else {
      lay.tie_burn_kg = (pl.burned_kg.empty() ? 0.0 : pl.burned_kg.back()) + gap_flow * gap_s;
      lay.tie_burn_sd_kg = std::max(o.segment_burn.rel_sd * lay.tie_burn_kg, o.segment_burn.min_sd_kg);
    }
    m.program.AddTerm(TiedMassResidual::Create(lay.tie_burn_kg, lay.tie_burn_sd_kg), {pl.mass_block, lay.mass_block},
                      ResidualTerm::kPrior, static_cast<int>(fi), -1);
    const aircraft::MassPrior p = m.aircraft.mass_prior();
    double* x = m.program.mutable_initial().data();
    x[m.program.block(lay.mass_block).offset] =
        std::clamp(x[m.program.block(pl.mass_block).offset] - lay.tie_burn_kg, p.lower_kg, p.upper_kg);
  }
}

// The active effects of flight fi that extend its steps, with the index of each in effects.active.
template <typename Visit>
void ForEachStepEffect(const SteModel& m, int fi, Visit visit) {
  const std::vector<EffectId>& active = m.options.effects.active;
  for (size_t i = 0; i < active.size(); ++i)
    if (active[i]->extends_the_model() && active[i]->AppliesTo(m.flights[fi])) visit(i, *active[i]);
}

// Each flight's constants of its step effects (Effect::FlightConstants), once per flight.
std::vector<double> FlightConstantsOf(const SteModel& m, int fi, std::vector<int>* first) {
  std::vector<double> out;
  ForEachStepEffect(m, fi, [&](size_t, const Effect& e) {
    first->push_back(static_cast<int>(out.size()));
    const std::vector<double> c = e.FlightConstants(m.flights[fi], m.options);
    out.insert(out.end(), c.begin(), c.end());
  });
  return out;
}

KinematicDragTerm KinematicDragTermAt(const SteModel& m, int fi, size_t t, const std::vector<double>& constants,
                                      const std::vector<int>& first_constant) {
  const trajectory::FlightSeries& f = m.flights[fi];
  const FlightLayout& lay = m.layout[fi];
  const ModelOptions& o = m.options;
  const size_t n = f.size(), lo = t == 0 ? 0 : t - 1, hi = t + 1 == n ? t : t + 1;
  KinematicDragTerm term;
  KinematicStepData& d = term.data;
  int mass_b = lay.mass_block;
  d.burned_kg = lay.burned_kg[t];
  d.wind_accel_mps2 = WindAcceleration(f, t);
  d.load_factor = RollLoadFactor(f, t);
  const StepInput input{f, t, lay.burned_icao_kg.empty() ? 0.0 : lay.burned_icao_kg[t]};
  ForEachStepEffect(m, fi, [&](size_t, const Effect& e) { e.PrepareStep(input, &d); });
  if (!lay.step_mass_blocks.empty()) {  // tied: the step's own mass carries the burn (interior steps)
    const int last = static_cast<int>(lay.step_mass_blocks.size()) - 1;
    mass_b = lay.step_mass_blocks[std::clamp(static_cast<int>(t) - 1, 0, last)];
    d.burned_kg = 0.0;
  }
  term.blocks = {m.polar_block, mass_b, lay.state_blocks[lo], lay.state_blocks[t], lay.state_blocks[hi]};
  const bool tau_observed = !f.temperature_obs_K.empty() && std::isfinite(f.temperature_obs_K[t]);
  d.tau_obs_K = tau_observed ? f.temperature_obs_K[t] : -1.0;
  d.dT_K = o.dT_K;
  // The effects' blocks: every shared one first, then the flight's, each in
  // registry order, then a sampled thrust level.
  auto slot = [&](int block) {
    term.blocks.push_back(block);
    term.effect_block_sizes.push_back(m.program.block(block).size);
    return static_cast<int>(term.blocks.size()) - 1;
  };
  term.hooks.constants = constants;
  size_t k = 0;
  ForEachStepEffect(m, fi, [&](size_t, const Effect& e) {
    EffectHook h;
    h.effect = &e;
    h.first_constant = first_constant[k++];
    term.hooks.hooks.push_back(h);
  });
  for (bool per_flight : {false, true}) {
    k = 0;
    ForEachStepEffect(m, fi, [&](size_t i, const Effect& e) {
      EffectHook& h = term.hooks.hooks[k++];
      const std::vector<EffectBlock> specs = e.blocks();
      h.slots.resize(specs.size(), -1);
      const std::vector<int>& blocks = per_flight ? lay.effect_blocks[i] : m.shared_effect_blocks[i];
      size_t b = 0;
      for (size_t j = 0; j < specs.size(); ++j)
        if (specs[j].per_flight == per_flight) {
          const int block = blocks[b++];
          if (specs[j].in_step) h.slots[j] = slot(block);
        }
    });
  }
  for (EffectHook& h : term.hooks.hooks)  // the blocks that enter the step, in Effect::blocks() order
    h.slots.erase(std::remove(h.slots.begin(), h.slots.end(), -1), h.slots.end());
  if (m.LevelBlockOf(fi) >= 0) term.hooks.thrust_level = slot(m.LevelBlockOf(fi));
  return term;
}

void BuildKinematicFlight(SteModel& m, int fi) {
  const trajectory::FlightSeries& f = m.flights[fi];
  const ModelOptions& o = m.options;
  FlightLayout& lay = m.layout[fi];
  const size_t n = f.size();
  lay.mass_block = AddMassBlock(m, BlockName("mass", fi), fi, -1);
  // The effects' per-flight blocks; an effect that observes the speed itself
  // (a wind in the groundspeed) replaces the base model's speed observation.
  lay.effect_blocks.assign(o.effects.active.size(), {});
  const Effect* speed_effect = nullptr;
  int speed_block = -1;
  ForEachStepEffect(m, fi, [&](size_t i, const Effect& e) {
    for (const EffectBlock& spec : e.blocks())
      if (spec.per_flight) lay.effect_blocks[i].push_back(AddEffectBlock(m, BlockName(spec.prior.name, fi), spec, fi));
    if (e.observes_speed() && !lay.effect_blocks[i].empty()) speed_effect = &e, speed_block = lay.effect_blocks[i][0];
  });
  for (size_t t = 0; t < n; ++t) {
    const int sb = m.program.AddBlock(BlockName("state", fi, t),
                                      {f.altitude_m[t], f.tas_mps[t]});
    lay.state_blocks.push_back(sb);
    const double h_obs = trajectory::ObservedOr(f.altitude_obs_m, t, f.altitude_m[t]);
    const double v_obs = trajectory::ObservedOr(f.tas_obs_mps, t, f.tas_mps[t]);
    const double mean[2] = {h_obs, v_obs}, sd[2] = {o.obs_sigma_h_m, speed_effect ? 0.0 : o.obs_sigma_v_mps};
    m.program.AddTerm(NormalPrior<2>::Create(mean, sd), {sb}, ResidualTerm::kObservation, fi, static_cast<int>(t),
                      ResidualTerm::kAltitudeAndSpeed);
    if (speed_effect)
      m.program.AddTerm(speed_effect->SpeedObservation(v_obs, o.obs_sigma_v_mps), {sb, speed_block},
                        ResidualTerm::kObservation, fi, static_cast<int>(t), ResidualTerm::kGroundspeed);
  }
  std::vector<int> first_constant;
  const std::vector<double> constants = FlightConstantsOf(m, fi, &first_constant);
  // The burn each step's mass loses as the effects prepare it (StepMass reads it
  // in effect models): the drag term's, and at the ends, which have none, the same rule.
  const bool effects = o.effects.any();
  if (effects) lay.step_burned_kg.resize(n);
  for (size_t t = 0; t < n; ++t) {
    if (t == 0 || t + 1 == n) {
      if (effects) lay.step_burned_kg[t] = KinematicDragTermAt(m, fi, t, constants, first_constant).data.burned_kg;
      lay.drag_terms.push_back(-1);
      continue;
    }
    const int prev = lay.state_blocks[t - 1], cur = lay.state_blocks[t], next = lay.state_blocks[t + 1];
    const int step = static_cast<int>(t);
    m.program.AddTerm(TrajectorySmoothness::Create(f.dt_s, o.vaccel_walk_sd_mps2, o.accel_walk_sd_mps2),
                      {prev, cur, next}, ResidualTerm::kSmoothness, fi, step);
    if (t < f.vs_obs_mps.size() && std::isfinite(f.vs_obs_mps[t]))
      m.program.AddTerm(VerticalRateObservation::Create(f.vs_obs_mps[t], o.obs_sigma_vs_mps, f.dt_s), {prev, next},
                        ResidualTerm::kObservation, fi, step, ResidualTerm::kVerticalRate);
    if (f.EnergyExcluded(t)) {  // the trajectory is fitted there, its energy balance is not
      if (effects) lay.step_burned_kg[t] = KinematicDragTermAt(m, fi, t, constants, first_constant).data.burned_kg;
      lay.drag_terms.push_back(-1);
      continue;
    }
    if (o.mass_model == MassModel::kTied) {
      const aircraft::MassPrior p = m.aircraft.mass_prior();
      const double burned = lay.burned_kg[t];
      const int mass_b =
          m.program.AddBlock(BlockName("mass", fi, t), {p.mean_kg - burned});
      m.program.SetBounds(mass_b, 0, p.lower_kg, p.upper_kg);
      m.program.AddTerm(TiedMassResidual::Create(burned, o.mass_within_sd_kg), {lay.mass_block, mass_b},
                        ResidualTerm::kPrior, fi, step);
      lay.step_mass_blocks.push_back(mass_b);
    }
    KinematicDragTerm term = KinematicDragTermAt(m, fi, t, constants, first_constant);
    const KinematicStepData& d = term.data;
    if (effects) lay.step_burned_kg[t] = d.burned_kg;
    lay.drag_terms.push_back(static_cast<int>(m.program.terms().size()));
    ceres::CostFunction* cost = nullptr;
    const AeroContext& ctx = m.ContextOf(fi);
    if (effects)
      cost = KinematicEffectDragResidual::Create(ctx, o.sigma_cd, f.dt_s, std::move(term.hooks), term.data,
                                                 term.effect_block_sizes);
    else if (m.LevelBlockOf(fi) >= 0)
      cost = KinematicLevelDragResidual::Create(ctx, o.sigma_cd, f.dt_s, d.burned_kg, d.tau_obs_K, d.dT_K,
                                                d.wind_accel_mps2, d.load_factor);
    else
      cost = KinematicDragResidual::Create(ctx, o.sigma_cd, f.dt_s, d.burned_kg, d.tau_obs_K, d.dT_K,
                                           d.wind_accel_mps2, d.load_factor);
    m.program.AddTerm(cost, term.blocks, ResidualTerm::kDragCoefficient, fi, step);
  }
}

}  // namespace

SteModel BuildSteModel(const aircraft::AircraftSpec& aircraft, std::vector<trajectory::FlightSeries> flights,
                       const ModelOptions& options) {
  std::string why;
  if (!options.Validate(&why)) throw std::invalid_argument("BuildSteModel: " + why);
  if (flights.empty()) throw std::invalid_argument("BuildSteModel: no flights");
  SteModel m;
  m.aircraft = aircraft;
  m.options = options;
  m.context.wing_area_m2 = aircraft.wing_area_m2;
  m.context.aspect_ratio = aircraft.aspect_ratio;
  m.context.thrust = aircraft.MakeThrust(options.thrust_form);
  m.flights = std::move(flights);
  m.layout.resize(m.flights.size());
  AddPolarBlock(m);
  AddThrustLevel(m);
  for (const trajectory::FlightSeries& f : m.flights) CheckFlight(m, f);
  AddIdleLevel(m);
  AddSharedEffectBlocks(m);
  if (options.kind == ModelKind::kKinematic) FindMassTies(m);
  for (size_t fi = 0; fi < m.flights.size(); ++fi) {
    FlightLayout& lay = m.layout[fi];
    lay.tau_K = Temperatures(m.flights[fi], options.dT_K);
    const bool burn = options.fuel_burn && options.kind == ModelKind::kKinematic;
    const bool idle = RegimeOf(m.flights[fi]) == ThrustRegime::kIdle;
    const double level = idle ? options.idle_thrust.mean : options.EffectiveThrustLevel().mean;
    const AeroContext& ctx = m.ContextOf(static_cast<int>(fi));
    lay.burned_kg = FuelBurned(aircraft, ctx, m.flights[fi], burn, level);
    lay.model_burn_kg = lay.burned_kg.empty() ? 0.0 : lay.burned_kg.back();
    lay.burn_recorded = burn && trajectory::HasRecordedFuel(m.flights[fi]);
    if (lay.burn_recorded) lay.burned_kg = RecordedBurned(m.flights[fi]);
    if (options.effects.any()) lay.burned_icao_kg = FuelBurned(aircraft, ctx, m.flights[fi], true, level);
    lay.term_begin = static_cast<int>(m.program.terms().size());
    if (options.kind == ModelKind::kPaper)
      BuildPaperFlight(m, static_cast<int>(fi));
    else
      BuildKinematicFlight(m, static_cast<int>(fi));
    lay.term_end = static_cast<int>(m.program.terms().size());
  }
  if (options.kind == ModelKind::kKinematic && options.mass_model == MassModel::kPerFlight &&
      options.state_prior_normaliser) {
    // After all terms exist: the table is computed from the flight's own terms.
    const aircraft::MassPrior p = aircraft.mass_prior();
    for (size_t fi = 0; fi < m.flights.size(); ++fi) {
      const int f = static_cast<int>(fi), mass = m.layout[fi].mass_block;
      auto tables = TabulateStateLogDets(m, f, p.lower_kg, p.upper_kg);
      m.program.AddTerm(MassLogDetCost::Create(std::move(tables[0]), -1), {mass}, ResidualTerm::kPrior, f, -1);
      m.program.AddTerm(MassLogDetCost::Create(std::move(tables[1]), +1), {mass}, ResidualTerm::kMapOnly, f, -1);
    }
  }
  AddMassTies(m);
  if (options.use_recorded_mass) AddRecordedMassTerms(m);
  return m;
}

ThrustRegime RegimeOf(const trajectory::FlightSeries& f) {
  using trajectory::FlightPhase;
  switch (f.phase) {
    case FlightPhase::kClimb:
    case FlightPhase::kClimbHigh: return ThrustRegime::kMaxClimb;
    case FlightPhase::kDescent:
    case FlightPhase::kDescentLow: return ThrustRegime::kIdle;
    default: break;
  }
  throw std::invalid_argument("the " + std::string(trajectory::ToString(f.phase)) + " of '" + f.file +
                              "' has no thrust model (climbs take the maximum-climb thrust, descents idle; cruise "
                              "and level flight need fuel flow)");
}

bool SteModel::has_idle_descent() const {
  return std::any_of(flights.begin(), flights.end(),
                     [](const trajectory::FlightSeries& f) { return RegimeOf(f) == ThrustRegime::kIdle; });
}

double RecordedStartMass(const SteModel& m, int f) {
  const trajectory::FlightSeries& s = m.flights[f];
  const FlightLayout& lay = m.layout[f];
  double sum = 0;
  int n = 0;
  for (size_t t = 0; t < s.mass_obs_kg.size() && t < lay.burned_kg.size(); ++t)
    if (std::isfinite(s.mass_obs_kg[t])) sum += s.mass_obs_kg[t] + lay.burned_kg[t], ++n;
  return n > 0 ? sum / n : NAN;
}

SteModel RebuildWithOptions(const SteModel& m, const ModelOptions& options) {
  SteModel r = BuildSteModel(m.aircraft, m.flights, options);
  if (r.program.num_parameters() == m.program.num_parameters()) r.program.mutable_initial() = m.program.initial();
  return r;
}

double SteModel::StepMass(const double* x, int f, int t) const {
  const FlightLayout& lay = layout[f];
  if (!lay.step_mass_blocks.empty()) {
    // Per-step masses exist for every step (paper) or for interior steps (kinematic, tied).
    const int offset = options.kind == ModelKind::kKinematic ? 1 : 0;
    int idx = std::clamp(t - offset, 0, static_cast<int>(lay.step_mass_blocks.size()) - 1);
    return x[program.block(lay.step_mass_blocks[idx]).offset];
  }
  const double m_f = x[program.block(lay.mass_block).offset];
  if (!options.effects.any() || lay.step_burned_kg.empty()) return m_f - lay.burned_kg[t];
  return m_f - FlightModifiers(x, f).fuel_factor * lay.step_burned_kg[t];
}

StepModifiers<double> SteModel::FlightModifiers(const double* x, int f) const {
  StepModifiers<double> mod;
  ForEachStepEffect(*this, f, [&](size_t i, const Effect& e) {
    const double* blocks[kMaxEffectBlocks];
    size_t k = 0, shared = 0, own = 0;
    for (const EffectBlock& spec : e.blocks()) {
      const int b = spec.per_flight ? layout[f].effect_blocks[i][own++] : shared_effect_blocks[i][shared++];
      if (spec.in_step) blocks[k++] = x + program.block(b).offset;
    }
    e.ModifyStep(blocks, &mod);
  });
  return mod;
}

KinematicEffectDragResidual SteModel::EffectDragStep(int fi, size_t t, std::vector<int>* blocks) const {
  std::vector<int> first_constant;
  const std::vector<double> constants = FlightConstantsOf(*this, fi, &first_constant);
  KinematicDragTerm term = KinematicDragTermAt(*this, fi, t, constants, first_constant);
  *blocks = term.blocks;
  return KinematicEffectDragResidual(ContextOf(fi), options.sigma_cd, flights[fi].dt_s, std::move(term.hooks),
                                     term.data);
}

int SteModel::EffectBlockOf(EffectId e, int f) const {
  const std::vector<EffectId>& active = options.effects.active;
  const auto it = std::find(active.begin(), active.end(), e);
  if (it == active.end()) return -1;
  const size_t i = it - active.begin();
  const std::vector<int>& blocks = f < 0 ? shared_effect_blocks[i] : layout[f].effect_blocks[i];
  return blocks.empty() ? -1 : blocks.front();
}

double SteModel::MeanMass(const double* x, int f) const {
  const int n = static_cast<int>(flights[f].size());
  double s = 0;
  for (int t = 0; t < n; ++t) s += StepMass(x, f, t);
  return s / n;
}

std::vector<int> SteModel::SharedEffectBlocks() const {
  std::vector<int> out;
  for (const std::vector<int>& blocks : shared_effect_blocks) out.insert(out.end(), blocks.begin(), blocks.end());
  if (thrust_level_block >= 0) out.push_back(thrust_level_block);
  return out;
}

int SteModel::num_steps() const {
  int n = 0;
  for (const auto& f : flights) n += static_cast<int>(f.size());
  return n;
}

int SteModel::num_drag_terms() const {
  int n = 0;
  for (const auto& l : layout)
    for (int d : l.drag_terms) n += d >= 0;
  return n;
}

std::vector<StepRecord> SteModel::Steps(const double* x, int fi) const {
  const trajectory::FlightSeries& f = flights[fi];
  std::vector<StepRecord> out(f.size());
  for (size_t t = 0; t < f.size(); ++t) {
    StepRecord& r = out[t];
    r.time_s = f.time_s[t];
    r.h_obs_m = trajectory::ObservedOr(f.altitude_obs_m, t, f.altitude_m[t]);
    r.tas_obs_mps = trajectory::ObservedOr(f.tas_obs_mps, t, f.tas_mps[t]);
    r.accel_obs_mps2 = f.accel_mps2[t];
    r.vs_obs_mps = trajectory::ObservedOr(f.vs_obs_mps, t, f.vs_mps[t]);
    r.gamma_obs_rad = f.gamma_rad[t];
    r.has_drag_term = layout[fi].drag_terms[t] >= 0;
  }
  if (options.kind == ModelKind::kPaper)
    FillPaperSteps(x, fi, &out);
  else
    FillKinematicSteps(x, fi, &out);
  return out;
}

void SteModel::FillPaperSteps(const double* x, int fi, std::vector<StepRecord>* out) const {
  const FlightLayout& lay = layout[fi];
  const double cd0 = Cd0(x), e = Oswald(x);
  for (size_t t = 0; t < out->size(); ++t) {
    StepRecord& r = (*out)[t];
    const double* s = x + program.block(lay.state_blocks[t]).offset;
    r.tas_mps = s[0];
    r.accel_mps2 = s[1];
    r.vs_mps = s[2];
    r.tau_K = s[3];
    r.h_m = s[4];
    r.gamma_rad = s[5];
    r.mass_kg = StepMass(x, fi, static_cast<int>(t));
    const StepAero<double> a = EvaluateStep(context, cd0, e, r.mass_kg, r.tas_mps, r.accel_mps2, r.vs_mps, r.tau_K,
                                            r.h_m, r.gamma_rad);
    r.thrust_N = a.thrust_N;
    r.cl = a.cl;
    r.cd_energy = a.cd_energy;
    r.cd_polar = a.cd_polar;
    r.delta_cd = a.delta_cd();
  }
}

void SteModel::FillKinematicSteps(const double* x, int fi, std::vector<StepRecord>* out) const {
  const trajectory::FlightSeries& f = flights[fi];
  const FlightLayout& lay = layout[fi];
  const size_t n = f.size();
  std::vector<int> first_constant;
  const std::vector<double> constants = FlightConstantsOf(*this, fi, &first_constant);
  std::vector<const double*> p;
  for (size_t t = 0; t < n; ++t) {
    StepRecord& r = (*out)[t];
    const double* s = x + program.block(lay.state_blocks[t]).offset;
    r.h_m = s[0];
    r.tas_mps = s[1];
    // The fit's central differences; one-sided at the flight's ends, which have no Delta C_D term.
    const size_t lo = t == 0 ? 0 : t - 1, hi = t + 1 == n ? t : t + 1;
    const double* sl = x + program.block(lay.state_blocks[lo]).offset;
    const double* sh = x + program.block(lay.state_blocks[hi]).offset;
    const double span = (hi - lo) * f.dt_s;
    r.vs_mps = (sh[0] - sl[0]) / span;  // the pressure-altitude rate, beside its observation
    r.accel_mps2 = (sh[1] - sl[1]) / span;
    // The step as the fit evaluates it, effects included (KinematicDragTermAt).
    KinematicDragTerm term = KinematicDragTermAt(*this, fi, t, constants, first_constant);
    p.clear();
    for (int b : term.blocks) p.push_back(x + program.block(b).offset);
    const KinematicEffectDragResidual step(ContextOf(fi), options.sigma_cd, f.dt_s, std::move(term.hooks), term.data);
    KinematicStep<double> k;
    if (!step.Step(p.data(), r.vs_mps, r.accel_mps2, &k)) {
      // Outside the physics (only at an end step, where no term constrains it): no energy balance.
      r.tau_K = r.gamma_rad = r.mass_kg = r.thrust_N = r.cl = r.cd_energy = r.cd_polar = r.delta_cd = NAN;
      continue;
    }
    r.tau_K = k.tau_K;
    r.gamma_rad = std::asin(k.sin_gamma);
    r.mass_kg = k.mass_kg;
    r.thrust_N = k.aero.thrust_N;
    r.cl = k.aero.cl;
    r.cd_energy = k.aero.cd_energy;
    r.cd_polar = k.aero.cd_polar;
    r.delta_cd = k.aero.delta_cd();
  }
}

}  // namespace ste::model
