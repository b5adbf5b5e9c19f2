#include "ste/model/kinematic_gradient.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>

namespace ste::model {
std::unique_ptr<KinematicFusedGradient> KinematicFusedGradient::Create(const SteModel& m) {
  const ModelOptions& o = m.options;
  if (o.kind != ModelKind::kKinematic || o.mass_model == MassModel::kTied) return nullptr;
  const bool effects = o.effects.any();
  for (EffectId id : o.effects.active)  // its own speed observation: not the fused one
    if (id->observes_speed() && std::any_of(m.flights.begin(), m.flights.end(), [&](const auto& f) { return id->AppliesTo(f); }))
      return nullptr;
  std::unique_ptr<KinematicFusedGradient> g(new KinematicFusedGradient(m));
  const std::vector<int> shared = m.SharedEffectBlocks();
  if (effects)
    for (int b : shared) g->effect_shared_.push_back(m.program.block(b).offset);
  g->cd0_ = m.program.block(m.polar_block).offset;
  g->level_ = m.thrust_level_block >= 0 ? m.program.block(m.thrust_level_block).offset : -1;
  g->idle_level_ = m.idle_level_block >= 0 ? m.program.block(m.idle_level_block).offset : -1;
  g->inv_sigma_h_ = 1.0 / o.obs_sigma_h_m;
  g->inv_sigma_v_ = 1.0 / o.obs_sigma_v_mps;
  g->inv_sigma_vs_ = 1.0 / o.obs_sigma_vs_mps;
  // The per-step data, as BuildKinematicFlight sets them.
  for (size_t fi = 0; fi < m.flights.size(); ++fi) {
    const trajectory::FlightSeries& f = m.flights[fi];
    const FlightLayout& lay = m.layout[fi];
    Flight fl;
    fl.mass = m.program.block(lay.mass_block).offset;
    const int level_block = m.LevelBlockOf(static_cast<int>(fi));
    fl.level = level_block >= 0 ? m.program.block(level_block).offset : -1;
    fl.level_sum = level_block >= 0 && level_block == m.idle_level_block ? 3 : 2;
    fl.inv_2dt = 0.5 / f.dt_s;
    const double sqrt_dt = std::sqrt(f.dt_s);
    fl.w_h = 1.0 / (f.dt_s * o.vaccel_walk_sd_mps2 * sqrt_dt);
    fl.w_v = 1.0 / (f.dt_s * o.accel_walk_sd_mps2 * sqrt_dt);
    const size_t n = f.size();
    for (size_t t = 0; t < n; ++t) {
      Step s;
      s.state = m.program.block(lay.state_blocks[t]).offset;
      s.h_obs = trajectory::ObservedOr(f.altitude_obs_m, t, f.altitude_m[t]);
      s.v_obs = trajectory::ObservedOr(f.tas_obs_mps, t, f.tas_mps[t]);
      const bool interior = t > 0 && t + 1 < n;
      s.interior = interior;
      s.has_vs = interior && t < f.vs_obs_mps.size() && std::isfinite(f.vs_obs_mps[t]);
      if (s.has_vs) s.vs_obs = f.vs_obs_mps[t];
      if (interior && f.EnergyExcluded(t)) {
        // no Delta C_D term: smoothness and the vertical rate only
      } else if (interior && effects) {
        std::vector<int> blocks;
        KinematicEffectDragResidual r = m.EffectDragStep(static_cast<int>(fi), t, &blocks);
        if (r.num_effect_slots() > kMaxEffectSlots) return nullptr;
        std::vector<EffectSlot> slots;
        for (size_t k = 5; k < blocks.size(); ++k) {
          EffectSlot es;
          es.offset = m.program.block(blocks[k]).offset;
          const auto it = std::find(shared.begin(), shared.end(), blocks[k]);
          if (it != shared.end()) es.shared = static_cast<int>(it - shared.begin());
          slots.push_back(es);
        }
        s.effect_drag = static_cast<int>(g->effect_drag_.size());
        g->effect_drag_.push_back(std::move(r));
        g->effect_slots_.push_back(std::move(slots));
      } else if (interior) {
        const bool tau_observed = !f.temperature_obs_K.empty() && std::isfinite(f.temperature_obs_K[t]);
        s.drag = static_cast<int>(g->drag_.size());
        g->drag_.emplace_back(m.ContextOf(static_cast<int>(fi)), o.sigma_cd, f.dt_s, lay.burned_kg[t],
                              tau_observed ? f.temperature_obs_K[t] : -1.0, o.dT_K, WindAcceleration(f, t),
                              RollLoadFactor(f, t));
      }
      fl.steps.push_back(s);
    }
    g->flights_.push_back(std::move(fl));
  }
  // Chunks of whole flights of at least kChunkSteps steps (the last one may be
  // shorter): the unit of parallel work, fixed by the model, not by the threads.
  int first = 0, steps = 0;
  for (int fi = 0; fi < static_cast<int>(g->flights_.size()); ++fi) {
    steps += static_cast<int>(g->flights_[fi].steps.size());
    if (steps >= kChunkSteps || fi + 1 == static_cast<int>(g->flights_.size())) {
      g->chunks_.push_back({first, fi + 1});
      first = fi + 1;
      steps = 0;
    }
  }
  for (size_t k = 0; k < m.program.terms().size(); ++k) {
    const ResidualTerm::Kind kind = m.program.terms()[k].kind;
    if (kind != ResidualTerm::kDragCoefficient && kind != ResidualTerm::kObservation &&
        kind != ResidualTerm::kSmoothness && kind != ResidualTerm::kMapOnly)
      g->other_terms_.push_back(static_cast<int>(k));
  }
  return g;
}

bool KinematicFusedGradient::AccumulateEffectStep(const double* x, int index, double cd0, double e, double mass,
                                                  double h, double v, double vs, double accel, ChunkSums* sums,
                                                  double* r_out, double* g_base, double* grad) const {
  // Jet slots 0-6: C_D0, e, mass, h, V, VS, a; 7...: the step's effect parameters.
  using J = EffectJet;
  const std::vector<EffectSlot>& slots = effect_slots_[index];
  const J polar[2] = {J(cd0, 0), J(e, 1)}, m(mass, 2), state[2] = {J(h, 3), J(v, 4)};
  J extra[kMaxEffectSlots];
  const J* p[5 + kMaxEffectSlots] = {polar, &m, nullptr, state, nullptr};
  for (size_t k = 0; k < slots.size(); ++k) {
    extra[k] = J(x[slots[k].offset], 7 + static_cast<int>(k));
    p[5 + k] = &extra[k];
  }
  J r;
  if (!effect_drag_[index].Residual(p, J(vs, 5), J(accel, 6), &r) || !std::isfinite(r.a)) return false;
  *r_out = r.a;
  if (!grad) return true;
  for (int i = 0; i < 7; ++i) g_base[i] = r.a * r.v[i];
  for (size_t k = 0; k < slots.size(); ++k) {
    const double gk = r.a * r.v[7 + k];
    if (slots[k].shared >= 0)
      sums->g_effects[slots[k].shared] += gk;
    else
      grad[slots[k].offset] += gk;  // the flight's own block: no other chunk writes it
  }
  return true;
}

bool KinematicFusedGradient::AccumulateChunk(const double* x, const Chunk& c, ChunkSums* sums, double* grad) const {
  double* g_polar = sums->g_polar;
  // Width 8 for the 8 quantities: whole SIMD registers (the last slot stays 0
  // when the thrust level is held fixed).
  using J8 = ceres::Jet<double, 8>;
  double sum = 0.0;  // sum of r^2
  const double cd0 = x[cd0_], e = x[cd0_ + 1];
  for (int fi = c.first; fi < c.last; ++fi) {
    const Flight& fl = flights_[fi];
    const double mass = x[fl.mass];
    const double level = fl.level >= 0 ? x[fl.level] : 1.0;
    const J8 level_jet = fl.level >= 0 ? J8(level, 7) : J8(1.0);
    const size_t n = fl.steps.size();
    for (size_t t = 0; t < n; ++t) {
      const Step& s = fl.steps[t];
      const double h = x[s.state], v = x[s.state + 1];
      // Observations of h and V.
      const double rh = (h - s.h_obs) * inv_sigma_h_, rv = (v - s.v_obs) * inv_sigma_v_;
      sum += rh * rh + rv * rv;
      if (grad) {
        grad[s.state] += rh * inv_sigma_h_;
        grad[s.state + 1] += rv * inv_sigma_v_;
      }
      if (!s.interior) continue;
      const int ip = fl.steps[t - 1].state, in = fl.steps[t + 1].state;
      // Smoothness (random walk of the first derivatives).
      const double sh = (x[in] - 2.0 * h + x[ip]) * fl.w_h, sv = (x[in + 1] - 2.0 * v + x[ip + 1]) * fl.w_v;
      sum += sh * sh + sv * sv;
      const double vs = (x[in] - x[ip]) * fl.inv_2dt, accel = (x[in + 1] - x[ip + 1]) * fl.inv_2dt;
      double gvs = 0.0, gaccel = 0.0;  // d cost / d VS and d a
      if (grad) {
        grad[ip] += sh * fl.w_h;
        grad[in] += sh * fl.w_h;
        grad[s.state] -= 2.0 * sh * fl.w_h;
        grad[ip + 1] += sv * fl.w_v;
        grad[in + 1] += sv * fl.w_v;
        grad[s.state + 1] -= 2.0 * sv * fl.w_v;
      }
      if (s.has_vs) {
        const double r = (vs - s.vs_obs) * inv_sigma_vs_;
        sum += r * r;
        gvs += r * inv_sigma_vs_;
      }
      if (s.drag < 0 && s.effect_drag < 0) {  // an energy-excluded step
        if (grad) {
          grad[in] += gvs * fl.inv_2dt;
          grad[ip] -= gvs * fl.inv_2dt;
        }
        continue;
      }
      // Delta C_D.
      if (s.effect_drag >= 0) {
        double r, gb[7];
        if (!AccumulateEffectStep(x, s.effect_drag, cd0, e, mass, h, v, vs, accel, sums, &r, gb, grad)) return false;
        sum += r * r;
        if (!grad) continue;
        g_polar[0] += gb[0];
        g_polar[1] += gb[1];
        grad[fl.mass] += gb[2];
        grad[s.state] += gb[3];
        grad[s.state + 1] += gb[4];
        gvs += gb[5];
        gaccel += gb[6];
        grad[in] += gvs * fl.inv_2dt;
        grad[ip] -= gvs * fl.inv_2dt;
        grad[in + 1] += gaccel * fl.inv_2dt;
        grad[ip + 1] -= gaccel * fl.inv_2dt;
        continue;
      }
      const KinematicDragResidual& d = drag_[s.drag];
      if (grad) {
        J8 r;
        if (!d.Residual(J8(cd0, 0), J8(e, 1), J8(mass, 2), J8(h, 3), J8(v, 4), J8(vs, 5), J8(accel, 6), level_jet,
                        &r))
          return false;
        if (!std::isfinite(r.a)) return false;
        sum += r.a * r.a;
        g_polar[0] += r.a * r.v[0];
        g_polar[1] += r.a * r.v[1];
        g_polar[fl.level_sum] += r.a * r.v[7];
        grad[fl.mass] += r.a * r.v[2];
        grad[s.state] += r.a * r.v[3];
        grad[s.state + 1] += r.a * r.v[4];
        gvs += r.a * r.v[5];
        gaccel += r.a * r.v[6];
        // VS and a are central differences of h and V.
        grad[in] += gvs * fl.inv_2dt;
        grad[ip] -= gvs * fl.inv_2dt;
        grad[in + 1] += gaccel * fl.inv_2dt;
        grad[ip + 1] -= gaccel * fl.inv_2dt;
      } else {
        double r;
        if (!d.Residual(cd0, e, mass, h, v, vs, accel, level, &r) || !std::isfinite(r)) return false;
        sum += r * r;
      }
    }
  }
  sums->sum = sum;
  return true;
}

bool KinematicFusedGradient::CostAndGradient(const double* x, double* cost, double* grad) const {
  const int n_par = model_.program.num_parameters();
  if (grad) std::fill(grad, grad + n_par, 0.0);
  // Flight-local gradient entries are written in place (flights do not share
  // states or masses); the sums and the polar's gradient are kept per chunk and
  // added in chunk order, so the result is the same for any number of threads.
  const int nc = static_cast<int>(chunks_.size());
  thread_local std::vector<ChunkSums> part;  // the caller's; workers see it through `p`
  part.assign(nc, ChunkSums{});
  for (ChunkSums& c : part) c.g_effects.assign(effect_shared_.size(), 0.0);
  ChunkSums* p = part.data();
#if defined(_OPENMP)
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) if (threads_ > 1 && nc > 1)
#endif
  for (int k = 0; k < nc; ++k) p[k].ok = AccumulateChunk(x, chunks_[k], &p[k], grad);
  double sum = 0.0, g_cd0 = 0.0, g_e = 0.0, g_level = 0.0, g_idle = 0.0;
  std::vector<double> g_effects(effect_shared_.size(), 0.0);
  for (const ChunkSums& c : part) {
    if (!c.ok) return false;
    sum += c.sum;
    g_cd0 += c.g_polar[0];
    g_e += c.g_polar[1];
    g_level += c.g_polar[2];
    g_idle += c.g_polar[3];
    for (size_t j = 0; j < g_effects.size(); ++j) g_effects[j] += c.g_effects[j];
  }
  if (grad) {
    grad[cd0_] += g_cd0;
    grad[cd0_ + 1] += g_e;
    if (level_ >= 0) grad[level_] += g_level;  // effect steps carry the level in g_effects instead
    if (idle_level_ >= 0) grad[idle_level_] += g_idle;
    for (size_t j = 0; j < g_effects.size(); ++j) grad[effect_shared_[j]] += g_effects[j];
  }
  *cost = 0.5 * sum;
  if (grad == nullptr) {
    double rest = 0.0;
    if (!model_.program.AccumulateTerms(x, other_terms_, &rest, nullptr)) return false;
    *cost += rest;
    return std::isfinite(*cost);
  }
  if (!model_.program.AccumulateTerms(x, other_terms_, cost, grad)) return false;
  for (int i = 0; i < n_par; ++i)
    if (!std::isfinite(grad[i])) return false;
  return std::isfinite(*cost);
}

}  // namespace ste::model
