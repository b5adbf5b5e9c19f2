#include "ste/fit/posterior.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <sstream>

#include "ste/fit/e_path.h"
#include "ste/fit/pipeline.h"
#include "ste/model/laplace_preconditioner.h"
#include "ste/model/log_density.h"

namespace ste::fit {
namespace {

std::string Fmt(double v, int prec = 4) {
  std::ostringstream s;
  s.precision(prec);
  s << v;
  return s.str();
}

// Pools chain c's column j over the first n draws into an (n x chains) matrix.
Eigen::MatrixXd Column(const std::vector<Eigen::MatrixXd>& values, int j, int n) {
  Eigen::MatrixXd m(n, values.size());
  for (size_t c = 0; c < values.size(); ++c) m.col(c) = values[c].col(j).head(n);
  return m;
}

// Pearson correlation of two equally shaped draw matrices (all chains pooled).
double Correlation(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::ArrayXd x = a.reshaped().array() - a.mean(), y = b.reshaped().array() - b.mean();
  const double den = std::sqrt((x * x).sum() * (y * y).sum());
  return den > 0 ? (x * y).sum() / den : NAN;
}

// `label` names the quantity in the warnings (default: its column name).
void CheckSummary(const diagnostics::ParameterSummary& s, std::vector<Finding>* w, const std::string& label = "") {
  const std::string& n = label.empty() ? s.name : label;
  if (std::isfinite(s.rhat) && s.rhat > 1.01)
    w->push_back({FindingCode::kRhatHigh, n + ": R-hat " + Fmt(s.rhat) + " > 1.01 (chains disagree; run longer or reparameterise)",
                  s.name, {{"rhat", s.rhat}}});
  if (std::isfinite(s.ess_bulk) && s.ess_bulk < 400)
    w->push_back({FindingCode::kEssBulkLow, n + ": bulk ESS " + Fmt(s.ess_bulk, 3) + " < 400", s.name, {{"ess_bulk", s.ess_bulk}}});
  if (std::isfinite(s.ess_tail) && s.ess_tail < 400)
    w->push_back({FindingCode::kEssTailLow, n + ": tail ESS " + Fmt(s.ess_tail, 3) + " < 400", s.name, {{"ess_tail", s.ess_tail}}});
  if (!std::isfinite(s.rhat))
    w->push_back({FindingCode::kRhatUnavailable, n + ": R-hat not available (constant or non-finite draws)", s.name});
}

// Share of draws within 1 % of the bound's width from a bound.
double ShareNearBound(const Eigen::MatrixXd& d, double lo, double hi) {
  const double tol = 0.01 * (hi - lo);
  int n = 0;
  for (int i = 0; i < d.size(); ++i) n += (d.data()[i] - lo < tol) || (hi - d.data()[i] < tol);
  return d.size() ? static_cast<double>(n) / d.size() : 0.0;
}

}  // namespace

namespace {

// The paper's model with z_t = Delta C_D_t / sigma_cd in place of a_t, and the
// MAP point mapped into it.
model::SteModel DeltaModel(const model::SteModel& m, const std::vector<double>& x_map, std::vector<double>* x_delta) {
  model::ModelOptions o = m.options;
  o.paper_delta_states = true;
  model::SteModel d = model::BuildSteModel(m.aircraft, m.flights, o);
  *x_delta = x_map;
  for (size_t f = 0; f < m.flights.size(); ++f) {
    const auto steps = m.Steps(x_map.data(), static_cast<int>(f));
    for (size_t t = 0; t < steps.size(); ++t)
      (*x_delta)[d.program.block(d.layout[f].state_blocks[t]).offset + 1] = steps[t].delta_cd / o.sigma_cd;
  }
  return d;
}

}  // namespace

model::Cd0Transform Cd0TransformFor(const model::SteModel& m, const MapResult& map) {
  const double cd0 = map.cd0, sd = map.laplace.cd0_sd;
  const bool piled = std::isnan(cd0) || Cd0OnItsBound(m, cd0) || !(sd > 0.0) || cd0 < 3.0 * sd;
  return piled ? model::Cd0Transform::kSoftplus : model::Cd0Transform::kLog;
}

namespace {

// Per chain: divergences, tree depth, step size, times, mean leapfrogs and
// acceptance, and the E-BFMI of its energy.
std::vector<ChainDiagnostics> DiagnoseChains(const mcmc::SampleResult& raw) {
  std::vector<ChainDiagnostics> out;
  const int i_leap = raw.StatIndex("n_leapfrog__"), i_acc = raw.StatIndex("accept_stat__");
  const Eigen::MatrixXd energy = raw.StatDraws("energy__");
  const Eigen::VectorXd bfmi = energy.size() ? diagnostics::Ebfmi(energy) : Eigen::VectorXd();
  for (size_t c = 0; c < raw.chains.size(); ++c) {
    const auto& ch = raw.chains[c];
    ChainDiagnostics d;
    d.divergences = ch.num_divergent;
    d.divergences_warmup = ch.num_divergent_warmup;
    d.max_depth_hits = ch.num_max_depth;
    d.step_size = ch.adaptation.step_size;
    d.warmup_seconds = ch.warmup_seconds;
    d.sampling_seconds = ch.sampling_seconds;
    d.evaluations = ch.num_evaluations;
    d.interrupted = ch.interrupted;
    d.error = ch.error;
    if (ch.stats.rows() > 0) {
      if (i_leap >= 0) d.mean_leapfrogs = ch.stats.col(i_leap).mean();
      if (i_acc >= 0) d.mean_accept = ch.stats.col(i_acc).mean();
    }
    if (static_cast<int>(c) < bfmi.size()) d.ebfmi = bfmi[c];
    out.push_back(d);
  }
  return out;
}

// What the summaries and the chains say against the posterior: R-hat and ESS,
// divergences, tree depth, E-BFMI, failed chains, e or C_D0 or a mass piled
// against a bound, an interruption.
void AddWarnings(const model::SteModel& m, int max_depth, Posterior* p) {
  const int nf = static_cast<int>(m.flights.size());
  const int n = p->draws_per_chain;
  for (const auto* s : {&p->cd0, &p->e, &p->k}) CheckSummary(*s, &p->warnings);
  if (p->has_thrust_factor) CheckSummary(p->thrust_factor, &p->warnings);
  std::vector<std::string> files;
  for (const auto& fl : m.flights) files.push_back(fl.file);
  const std::vector<std::string> flight_names = FlightNames(files);
  for (size_t f = 0; f < p->flight_mass.size(); ++f)
    CheckSummary(p->flight_mass[f], &p->warnings, "mass of flight " + flight_names[f]);
  int div = 0, depth = 0;
  for (const auto& d : p->chains) {
    div += d.divergences;
    depth += d.max_depth_hits;
    if (std::isfinite(d.ebfmi) && d.ebfmi < 0.3)
      p->warnings.push_back(
          {FindingCode::kEbfmiLow, "E-BFMI " + Fmt(d.ebfmi, 3) + " < 0.3 in a chain: the energy is poorly explored", "",
           {{"ebfmi", d.ebfmi}}});
    if (!d.error.empty()) p->warnings.push_back({FindingCode::kChainFailed, "a chain failed: " + d.error});
  }
  if (div)
    p->warnings.push_back({FindingCode::kDivergences, std::to_string(div) +
                                                          " divergent transitions after warm-up: the posterior has regions "
                                                          "the sampler cannot follow; results may be biased",
                           "", {{"count", static_cast<double>(div)}}});
  if (depth)
    p->warnings.push_back({FindingCode::kMaxTreeDepth,
                           std::to_string(depth) + " transitions hit the maximum tree depth " + std::to_string(max_depth),
                           "", {{"count", static_cast<double>(depth)}, {"max_depth", static_cast<double>(max_depth)}}});
  if (n >= 4) {
    const double e_near = ShareNearBound(Column(p->values, 1, n), m.options.e_min, m.options.e_max);
    if (e_near > 0.1)
      p->warnings.push_back({FindingCode::kEPiledAtBound, "e piles against a bound of its prior (" + Fmt(100 * e_near, 3) +
                                                              " % of draws within 1 % of it): the data do not identify e",
                             "e", {{"share", e_near}}});
    if (std::isfinite(p->cd0.q05) && p->cd0.q05 < 1e-3)
      p->warnings.push_back({FindingCode::kCd0PiledAtZero,
                             "C_D0 piles against 0 (5 % quantile " + Fmt(p->cd0.q05, 3) +
                                 "): the data imply less drag than the thrust model allows; see the sim-to-real gap "
                                 "(wind, thrust setting, mass)",
                             "cd0", {{"q05", p->cd0.q05}}});
    const aircraft::MassPrior mp = m.aircraft.mass_prior();
    for (int f = 0; f < nf; ++f) {
      const double near = ShareNearBound(Column(p->values, 3 + f, n), mp.lower_kg, mp.upper_kg);
      if (near > 0.1)
        p->warnings.push_back({FindingCode::kMassPiledAtBound, "mass of flight " + flight_names[f] +
                                                                   " piles against the OEW/MTOW bound (" +
                                                                   Fmt(100 * near, 3) + " % of draws)",
                               "mass_flight." + std::to_string(f + 1), {{"share", near}}});
    }
  }
  if (p->interrupted)
    p->warnings.push_back({FindingCode::kInterrupted, "sampling was interrupted: every chain is cut to the " +
                                                          std::to_string(n) +
                                                          " draws all chains completed; summaries use those",
                           "", {{"draws", static_cast<double>(n)}}});
}

}  // namespace

Posterior SamplePosterior(const model::SteModel& m_in, const MapResult& map, const mcmc::SamplerOptions& options,
                          const mcmc::ProgressCallback& progress, const std::atomic<bool>* stop,
                          bool reparameterise) {
  const auto t0 = std::chrono::steady_clock::now();
  Posterior p;
  // The paper's model is sampled with z = Delta C_D / sigma_cd in place of a.
  const bool delta = reparameterise && m_in.options.kind == model::ModelKind::kPaper;
  std::vector<double> x_start = reparameterise ? WhiteningCentre(m_in, map.x) : map.x;
  p.whitening_centre = x_start == map.x ? WhiteningCentreKind::kMap : WhiteningCentreKind::kMidpointOfE;
  model::SteModel delta_model;
  if (delta) delta_model = DeltaModel(m_in, map.x, &x_start);
  const model::SteModel& m = delta ? delta_model : m_in;
  p.cd0_transform = reparameterise ? Cd0TransformFor(m_in, map) : model::Cd0Transform::kLog;
  model::SteLogDensity target(m, p.cd0_transform);
  target.SetGradientThreads(options.gradient_threads);
  p.whitening_centre_e = m.Oswald(x_start.data());
  if (reparameterise) {
    // The conditional modes along e serve twice: as the shear's path, and to
    // find the mode of e's Laplace marginal, where the whitening is centred.
    // The MAP of e on (or near) a bound of its prior, or the prior's midpoint
    // in its place, is far from where e's draws lie once the data pin e (on large
    // fleets), and a centre off the draws costs step size and e's ESS; the
    // marginal's mode lies among them.
    const EProfile profile = ProfileAlongE(m, x_start, target);
    SetShearAlongE(m, profile, &target);
    std::vector<double> x;
    if (MarginalModeAlongE(m, profile, target, &x)) {
      x_start = std::move(x);
      p.whitening_centre = WhiteningCentreKind::kMarginalModeOfE;
      p.whitening_centre_e = m.Oswald(x_start.data());
    }
  }
  // Start strictly inside the bounds (2 % of a bounded range): a MAP on the
  // bound of e has no unconstrained image and a flat, misleading curvature there.
  const Eigen::VectorXd u0 = target.ToUnconstrained(x_start, 0.02);
  // Names of the recorded quantities.
  const int nf = static_cast<int>(m.flights.size());
  p.names = {"cd0", "e", "k"};
  for (int f = 0; f < nf; ++f) p.names.push_back("mass_flight." + std::to_string(f + 1));
  std::vector<int> step_mass_at;  // offsets of the per-step masses, flight by flight
  for (int f = 0; f < nf; ++f)
    for (size_t t = 0; t < m.layout[f].step_mass_blocks.size(); ++t) {
      p.names.push_back("mass_step." + std::to_string(f + 1) + "." + std::to_string(t + 1));
      step_mass_at.push_back(m.program.block(m.layout[f].step_mass_blocks[t]).offset);
    }
  const int level_at = m.thrust_level_block >= 0 ? m.program.block(m.thrust_level_block).offset : -1;
  if (level_at >= 0) p.names.push_back("thrust_factor");
  const int idle_at = m.idle_level_block >= 0 ? m.program.block(m.idle_level_block).offset : -1;
  if (idle_at >= 0) p.names.push_back("idle_thrust_level");

  std::unique_ptr<model::LaplacePreconditioned> pre;
  // Only these quantities are kept per draw, on their natural scale: the
  // unconstrained vector holds every latent state.
  mcmc::DrawRecorder recorder;
  recorder.names = p.names;
  recorder.record = [&](const Eigen::VectorXd& draw, Eigen::VectorXd* out) {
    std::vector<double> x;
    target.ToConstrained(pre ? pre->ToBase(draw) : draw, &x);
    int j = 0;
    (*out)[j++] = m.Cd0(x.data());
    (*out)[j++] = m.Oswald(x.data());
    (*out)[j++] = m.K(x.data());
    for (int f = 0; f < nf; ++f) (*out)[j++] = m.MeanMass(x.data(), f);
    for (int at : step_mass_at) (*out)[j++] = x[at];
    if (level_at >= 0) (*out)[j++] = x[level_at];
    if (idle_at >= 0) (*out)[j++] = x[idle_at];
  };
  if (reparameterise) {
    pre = std::make_unique<model::LaplacePreconditioned>(target, u0);
    // In the whitened coordinates the split integrator's reference is the
    // Laplace approximation itself, N(0, I), kept wherever the warm-up windows
    // agree with it within a factor 4 in variance and one sd in mean
    // (NutsOptions::reference_tolerance).
    mcmc::SamplerOptions so = options;
    if (so.integrator == mcmc::SamplerOptions::kGaussianSplit && so.reference_tolerance == 0.0)
      so.reference_tolerance = 4.0;
    p.raw = mcmc::RunChains(*pre, Eigen::VectorXd::Zero(u0.size()), so, progress, stop, &recorder);
  } else {
    p.raw = mcmc::RunChains(target, u0, options, progress, stop, &recorder);
  }
  p.reparameterised = reparameterise;
  p.sheared_along_e = target.sheared();
  p.interrupted = p.raw.interrupted;

  int n_min = -1;
  for (const auto& chain : p.raw.chains) {
    p.values.push_back(chain.draws);
    p.draws_completed.push_back(chain.num_draws_done);
    const int n = static_cast<int>(chain.draws.rows());
    n_min = n_min < 0 ? n : std::min(n_min, n);
  }
  p.draws_per_chain = std::max(n_min, 0);

  p.chains = DiagnoseChains(p.raw);

  // Summaries (need at least 4 draws in every chain).
  const int n = p.draws_per_chain;
  auto summarize = [&](int j) {
    return n >= 4 ? diagnostics::Summarize(Column(p.values, j, n), p.names[j])
                  : diagnostics::ParameterSummary{p.names[j], NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  };
  p.cd0 = summarize(0);
  p.e = summarize(1);
  p.k = summarize(2);
  for (int f = 0; f < nf; ++f) p.flight_mass.push_back(summarize(3 + f));
  for (size_t s = 0; s < step_mass_at.size(); ++s) p.step_mass.push_back(summarize(3 + nf + static_cast<int>(s)));
  if (level_at >= 0) {
    const int j = static_cast<int>(p.names.size()) - 1 - (idle_at >= 0);
    p.has_thrust_factor = true;
    p.thrust_factor = summarize(j);
    if (n >= 4) {
      const Eigen::MatrixXd f = Column(p.values, j, n);
      p.thrust_factor_cd0_corr = Correlation(f, Column(p.values, 0, n));
      for (int fl = 0; fl < nf; ++fl) p.thrust_factor_mass_corr.push_back(Correlation(f, Column(p.values, 3 + fl, n)));
    }
  }

  if (idle_at >= 0) {
    const int j = static_cast<int>(p.names.size()) - 1;
    p.has_idle_thrust_level = true;
    p.idle_thrust_level = summarize(j);
    if (n >= 4) p.idle_thrust_level_cd0_corr = Correlation(Column(p.values, j, n), Column(p.values, 0, n));
  }
  AddWarnings(m, options.max_depth, &p);
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

const char* ToString(WhiteningCentreKind kind) {
  switch (kind) {
    case WhiteningCentreKind::kMidpointOfE: return "midpoint_of_e";
    case WhiteningCentreKind::kMarginalModeOfE: return "marginal_mode_of_e";
    default: return "map";
  }
}

mcmc::StanCsvChain PosteriorStanCsv(const Posterior& p, int chain, const std::string& model_name,
                                    const std::vector<std::string>& flight_names) {
  // The sampler kept the constrained quantities of p.names (the recorder), so
  // its chain is already the CSV: lp__, the __ statistics, then those columns.
  mcmc::StanCsvChain csv = mcmc::MakeStanCsvChain(p.raw, chain, model_name);
  for (size_t f = 0; f < flight_names.size(); ++f)
    csv.extra_config.push_back({"flight." + std::to_string(f + 1), flight_names[f]});
  return csv;
}

}  // namespace ste::fit
