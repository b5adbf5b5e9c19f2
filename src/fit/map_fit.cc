#include "ste/fit/map_fit.h"

#include <nlopt.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ste::fit {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// Sets every mass parameter (per-flight and per-step) to OEW + f (MTOW - OEW).
void SetMassLevel(const model::SteModel& m, double fraction, double* x) {
  const aircraft::MassPrior p = m.aircraft.mass_prior();
  const double mass = p.lower_kg + fraction * (p.upper_kg - p.lower_kg);
  for (size_t fi = 0; fi < m.layout.size(); ++fi) {
    const auto& lay = m.layout[fi];
    if (lay.mass_block >= 0) x[m.program.block(lay.mass_block).offset] = mass;
    for (int b : lay.step_mass_blocks) x[m.program.block(b).offset] = mass;
  }
}

double RmsDeltaCd(const model::SteModel& m, const double* x) {
  double sum = 0;
  int n = 0;
  double r[8];
  for (size_t k = 0; k < m.program.terms().size(); ++k) {
    if (m.program.terms()[k].kind != model::ResidualTerm::kDragCoefficient) continue;
    if (!m.program.TermResiduals(static_cast<int>(k), x, r)) continue;
    const double d = r[0] * m.options.sigma_cd;
    sum += d * d;
    ++n;
  }
  return n ? std::sqrt(sum / n) : NAN;
}

bool Cd0OnBound(const model::SteModel& m, const double* x) { return m.Cd0(x) < 1e-5; }

// A fit of real data leaves whitened residuals of order 1 (a cost of about 0.5 per residual);
// a mean square of 2e4 (residuals of some 140 sd on average) means the solver stopped where
// nothing fits, such as at the prior of impossible data, whatever Ceres' termination says.
constexpr double kAbsurdCostPerResidual = 1e4;

int NumResiduals(const model::SteModel& m) {
  int n = 0;
  for (const auto& t : m.program.terms()) n += t.cost->num_residuals();
  return n;
}

bool CostAbsurd(const model::SteModel& m, double cost) {
  return !std::isfinite(cost) || cost > kAbsurdCostPerResidual * NumResiduals(m);
}

// Names the first term that cannot be evaluated at x: flight file and time step.
std::string FirstFailure(const model::SteModel& m, const double* x) {
  std::vector<double> r(m.program.max_residuals_per_term());
  int failures = 0;
  std::string first;
  for (size_t k = 0; k < m.program.terms().size(); ++k) {
    if (m.program.TermResiduals(static_cast<int>(k), x, r.data())) continue;
    if (failures++ == 0) {
      const auto& t = m.program.terms()[k];
      first = t.flight >= 0 ? "flight " + m.flights[t.flight].file : std::string("a shared term");
      if (t.flight >= 0 && t.step >= 0)
        first += ", step " + std::to_string(t.step + 1) + " (t = " + std::to_string(m.flights[t.flight].time_s[t.step]) +
                 " s from the window's start)";
    }
  }
  return first + "; " + std::to_string(failures) + " term(s) fail (non-physical state: speed, temperature or "
         "altitude out of range, or a path angle above 44 deg)";
}

void ComputeLaplace(const model::SteModel& m, std::vector<double>& x, const MapOptions& o, MapResult* r) {
  auto problem = m.program.MakeProblem(x.data());
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = o.threads;
  co.apply_loss_function = false;
  ceres::Covariance cov(co);
  double* polar = x.data() + m.program.block(m.polar_block).offset;
  std::vector<std::pair<const double*, const double*>> pairs = {{polar, polar}};
  const double* level = m.thrust_level_block >= 0 ? x.data() + m.program.block(m.thrust_level_block).offset : nullptr;
  if (level) pairs.emplace_back(level, level), pairs.emplace_back(polar, level);
  const double* idle = m.idle_level_block >= 0 ? x.data() + m.program.block(m.idle_level_block).offset : nullptr;
  if (idle) pairs.emplace_back(idle, idle), pairs.emplace_back(polar, idle);
  for (const auto& lay : m.layout)
    if (lay.mass_block >= 0) {
      const double* mb = x.data() + m.program.block(lay.mass_block).offset;
      pairs.emplace_back(mb, mb);
      if (level) pairs.emplace_back(mb, level);
    }
  LaplaceResult& L = r->laplace;
  L.flight_mass_sd_kg.assign(m.layout.size(), NAN);
  if (!cov.Compute(pairs, problem.get())) {
    L.ok = false;
    L.message = "covariance could not be computed (Jacobian rank-deficient at the MAP point)";
    return;
  }
  double c[4];
  cov.GetCovarianceBlock(polar, polar, c);
  L.ok = std::isfinite(c[0]) && std::isfinite(c[3]) && c[0] >= 0 && c[3] >= 0;
  L.cd0_sd = std::sqrt(c[0]);
  L.e_sd = std::sqrt(c[3]);
  L.cd0_e_corr = c[1] / (L.cd0_sd * L.e_sd);
  // k = 1 / (pi A e): delta method, sd_k = k sd_e / e.
  L.k_sd = r->k * L.e_sd / r->e;
  for (size_t fi = 0; fi < m.layout.size(); ++fi) {
    if (m.layout[fi].mass_block < 0) continue;
    const double* mb = x.data() + m.program.block(m.layout[fi].mass_block).offset;
    double v;
    cov.GetCovarianceBlock(mb, mb, &v);
    L.flight_mass_sd_kg[fi] = v >= 0 ? std::sqrt(v) : NAN;
  }
  // A level's Laplace sd and its correlation with C_D0.
  auto level_sd = [&](const double* block, double* sd, double* cd0_corr) {
    double v, c[2];
    cov.GetCovarianceBlock(block, block, &v);
    cov.GetCovarianceBlock(polar, block, c);
    *sd = v >= 0 ? std::sqrt(v) : NAN;
    *cd0_corr = c[0] / (L.cd0_sd * *sd);
  };
  if (level) {
    level_sd(level, &L.thrust_factor_sd, &L.thrust_factor_cd0_corr);
    L.thrust_factor_mass_corr.assign(m.layout.size(), NAN);
    for (size_t fi = 0; fi < m.layout.size(); ++fi) {
      if (m.layout[fi].mass_block < 0) continue;
      const double* mb = x.data() + m.program.block(m.layout[fi].mass_block).offset;
      double c;
      cov.GetCovarianceBlock(mb, level, &c);
      L.thrust_factor_mass_corr[fi] = c / (L.flight_mass_sd_kg[fi] * L.thrust_factor_sd);
    }
  }
  if (idle) level_sd(idle, &L.idle_thrust_level_sd, &L.idle_thrust_level_cd0_corr);
  if (!L.ok) L.message = "covariance of the polar is not positive";
}

}  // namespace

const char* ToString(GlobalStart g) {
  switch (g) {
    case GlobalStart::kAuto: return "auto";
    case GlobalStart::kAlways: return "always";
    case GlobalStart::kNever: return "never";
  }
  return "?";
}

bool FromString(const std::string& s, GlobalStart* g) {
  if (s == "auto") { *g = GlobalStart::kAuto; return true; }
  if (s == "always") { *g = GlobalStart::kAlways; return true; }
  if (s == "never") { *g = GlobalStart::kNever; return true; }
  return false;
}

bool MapOptions::Validate(std::string* why) const {
  auto fail = [&](const char* s) {
    if (why) *why = s;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  if (threads < 1) return fail("threads must be at least 1");
  if (!(function_tolerance > 0 && gradient_tolerance > 0 && parameter_tolerance > 0))
    return fail("tolerances must be positive");
  if (global_evaluations < 10) return fail("global_evaluations must be at least 10");
  if (sigma_profile_iterations < 1) return fail("sigma_profile_iterations must be at least 1");
  if (!(sigma_cd_floor > 0)) return fail("sigma_cd_floor must be positive");
  return true;
}

namespace {

LocalSolve SolveProgram(const model::ModelProgram& program, std::vector<double>* x, const MapOptions& o) {
  auto problem = program.MakeProblem(x->data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.num_threads = o.threads;
  so.minimizer_progress_to_stdout = o.verbose;
  so.logging_type = o.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  ceres::Solver::Summary s;
  ceres::Solve(so, problem.get(), &s);
  LocalSolve r;
  r.initial_cost = s.initial_cost;
  r.final_cost = s.final_cost;
  r.usable = s.IsSolutionUsable();
  r.converged = s.termination_type == ceres::CONVERGENCE;
  r.iterations = static_cast<int>(s.iterations.size());
  r.termination = ceres::TerminationTypeToString(s.termination_type);
  r.report = s.BriefReport();
  return r;
}

// A coordinate counts as on its bound within this fraction of its scale
// (the bound's magnitude, at least 1): Ceres projects onto the bound exactly,
// so anything looser would hold coordinates that merely came close.
constexpr double kOnBoundRelTol = 1e-9;
// Rounds of holding bound coordinates and re-solving: each round can only add
// the coordinates the previous solve pushed onto a bound; a handful suffices.
constexpr int kMaxActiveSetRounds = 4;

// The elements of every block that sit on a bound with the cost's gradient
// pointing out of the feasible side there (so the bound is active: moving
// inward would raise the cost), as (block, element) pairs, in block order.
std::vector<std::pair<int, int>> ActiveBounds(const model::ModelProgram& program, const std::vector<double>& x) {
  std::vector<std::pair<int, int>> active;
  std::vector<double> grad(x.size());
  double cost;
  if (!program.CostAndGradient(x.data(), &cost, grad.data())) return active;
  const auto& blocks = program.blocks();
  for (size_t b = 0; b < blocks.size(); ++b) {
    const model::ParameterBlock& pb = blocks[b];
    if (pb.constant) continue;
    for (int i = 0; i < pb.size; ++i) {
      const double v = x[pb.offset + i], g = grad[pb.offset + i];
      auto on = [&](double bound) {
        return std::isfinite(bound) && std::fabs(v - bound) <= kOnBoundRelTol * std::max(1.0, std::fabs(bound));
      };
      if ((on(pb.lower[i]) && g > 0) || (on(pb.upper[i]) && g < 0))
        active.emplace_back(static_cast<int>(b), i);
    }
  }
  return active;
}

}  // namespace

// Ceres keeps bounds by projecting each trust-region step onto them. With a
// coordinate on its bound (e at its prior's edge is the rule on real climbs)
// the step is computed as if that coordinate could move, the projection cuts
// it, progress stalls, and the relative-cost test then reports convergence
// while the other coordinates are still far from their optimum: from
// different starts such solves stop at costs tens of nats apart. So the
// coordinates whose bound is active are held there and the others solved
// again, until the set of active bounds no longer changes (an active-set
// method around Ceres' solver).
namespace {
// Which bound of its prior e sits on (within 1e-3 of the prior's span), if any.
struct EBound {
  bool at_min = false, at_max = false;
  bool any() const { return at_min || at_max; }
};
EBound EOnBound(const model::SteModel& m, double e) {
  const double span = m.options.e_max - m.options.e_min;
  return {e - m.options.e_min < 1e-3 * span, m.options.e_max - e < 1e-3 * span};
}
}  // namespace

LocalSolve SolveLocal(const model::SteModel& m, std::vector<double>* x, const MapOptions& o) {
  LocalSolve r = SolveProgram(m.program, x, o);
  std::vector<std::pair<int, int>> held;
  for (int round = 0; round < kMaxActiveSetRounds && r.usable; ++round) {
    const std::vector<std::pair<int, int>> active = ActiveBounds(m.program, *x);
    if (active.empty() || active == held) break;
    model::ModelProgram restricted = m.program;
    for (const auto& [block, element] : active) restricted.SetElementConstant(block, element);
    std::vector<double> x_try = *x;
    const LocalSolve again = SolveProgram(restricted, &x_try, o);
    held = active;
    if (!again.usable || !(again.final_cost <= r.final_cost)) break;
    const int iterations = r.iterations + again.iterations;
    const double initial_cost = r.initial_cost;
    *x = x_try;
    r = again;
    r.iterations = iterations;
    r.initial_cost = initial_cost;
  }
  return r;
}

double GlobalStartSearch(const model::SteModel& m, std::vector<double>* x, const MapOptions& o, std::string* note) {
  // With the latent states held fixed, only the Delta C_D terms and the priors
  // depend on (C_D0, e, masses): the other terms add a constant, so they are
  // left out of the search's objective.
  struct Ctx {
    const model::SteModel* m;
    std::vector<double> work;
    std::vector<int> terms;
    std::vector<double> r;
  } ctx{&m, *x, {}, std::vector<double>(m.program.max_residuals_per_term())};
  for (size_t k = 0; k < m.program.terms().size(); ++k) {
    const auto kind = m.program.terms()[k].kind;
    if (kind == model::ResidualTerm::kDragCoefficient || kind == model::ResidualTerm::kPrior ||
        kind == model::ResidualTerm::kMapOnly)
      ctx.terms.push_back(static_cast<int>(k));
  }
  const int polar = m.program.block(m.polar_block).offset;
  auto objective = [](unsigned, const double* p, double*, void* data) -> double {
    auto* c = static_cast<Ctx*>(data);
    c->work[c->m->program.block(c->m->polar_block).offset] = p[0];
    c->work[c->m->program.block(c->m->polar_block).offset + 1] = p[1];
    SetMassLevel(*c->m, p[2], c->work.data());
    double cost = 0;
    for (int k : c->terms) {
      if (!c->m->program.TermResiduals(k, c->work.data(), c->r.data())) return 1e300;
      for (int j = 0; j < c->m->program.terms()[k].cost->num_residuals(); ++j) cost += c->r[j] * c->r[j];
    }
    return 0.5 * cost;
  };
  nlopt::opt opt(nlopt::GN_DIRECT_L, 3);
  opt.set_lower_bounds({1e-3, m.options.e_min, 0.0});
  opt.set_upper_bounds({0.15, m.options.e_max, 1.0});
  opt.set_min_objective(objective, &ctx);
  opt.set_maxeval(o.global_evaluations);
  std::vector<double> p = {(*x)[polar], (*x)[polar + 1], 0.5};
  p[0] = std::min(std::max(p[0], 1e-3), 0.15);
  double best = NAN;
  try {
    opt.optimize(p, best);
    *note = "NLopt GN_DIRECT_L, " + std::to_string(o.global_evaluations) + " evaluations";
  } catch (const nlopt::roundoff_limited&) {
    // The point reached is usually fine: NLopt only could not improve further.
    *note = "NLopt stopped on round-off; its best point is used";
  } catch (const std::exception& e) {
    *note = std::string("NLopt failed: ") + e.what();
    return NAN;
  }
  (*x)[polar] = p[0];
  (*x)[polar + 1] = p[1];
  SetMassLevel(m, p[2], x->data());
  return best;
}

MapResult FitMap(model::SteModel& m, const MapOptions& o) {
  std::string why;
  if (!o.Validate(&why)) throw std::invalid_argument("FitMap: " + why);
  MapResult r;
  const auto t0 = Clock::now();
  std::vector<double> x = m.program.initial();
  if (!m.program.Cost(x.data(), &r.initial_cost)) {
    r.initial_cost = NAN;
    r.warnings.push_back({FindingCode::kStartNotEvaluable,
                          "the model cannot be evaluated at its starting point: " + FirstFailure(m, x.data())});
  }

  auto solve_once = [&](std::vector<double>* xx) {
    LocalSolve best = SolveLocal(m, xx, o);
    const bool auto_global = m.num_steps() <= o.auto_global_max_steps || !best.converged || Cd0OnBound(m, xx->data());
    const bool need_global = o.global_start == GlobalStart::kAlways || (o.global_start == GlobalStart::kAuto && auto_global);
    if (need_global) {
      const auto tg = Clock::now();
      // Keep the latent states of the local solution; search the shared parameters.
      std::vector<double> xg = *xx;
      std::string note;
      GlobalStartSearch(m, &xg, o, &note);
      LocalSolve second = SolveLocal(m, &xg, o);
      r.global_start_used = true;
      r.global_start_note = note;
      r.global_seconds += Seconds(tg);
      if (second.usable && (!best.usable || second.final_cost < best.final_cost - 1e-9 * std::fabs(best.final_cost))) {
        r.global_start_improved = true;
        *xx = xg;
        best = second;
      }
    }
    // e is the least identified direction of a climb, and its profile can fall
    // towards both bounds (a small flat hump between them): a solve that ends on
    // one bound is restarted from the other and the lower cost kept, so that the
    // answer does not depend on the side the start was on.
    const int e_index = m.program.block(m.polar_block).offset + 1;
    const EBound end = EOnBound(m, (*xx)[e_index]);
    if (best.usable && end.any()) {
      std::vector<double> xo = *xx;
      xo[e_index] = end.at_min ? m.options.e_max : m.options.e_min;
      LocalSolve other = SolveLocal(m, &xo, o);
      if (other.usable && other.final_cost < best.final_cost - 1e-9 * std::fabs(best.final_cost)) {
        *xx = xo;
        best = other;
      }
    }
    return best;
  };

  LocalSolve s = solve_once(&x);
  r.sigma_cd = m.options.sigma_cd;
  if (m.options.estimate_sigma_cd) {
    // Profile: alternate MAP and sigma_cd = RMS(Delta C_D). Optimising sigma_cd
    // jointly would be unbounded (the latents can drive Delta C_D to zero).
    for (int it = 0; it < o.sigma_profile_iterations; ++it) {
      const double rms = RmsDeltaCd(m, x.data());
      const double next = std::max(rms, o.sigma_cd_floor);
      ++r.sigma_profile_steps;
      if (!std::isfinite(rms) || std::fabs(next - r.sigma_cd) < 0.01 * r.sigma_cd) break;
      model::ModelOptions opts = m.options;
      opts.sigma_cd = next;
      m = model::RebuildWithOptions(m, opts);
      r.sigma_cd = next;
      s = solve_once(&x);
    }
    if (r.sigma_cd <= o.sigma_cd_floor * 1.0001)
      r.warnings.push_back({FindingCode::kSigmaCdAtFloor,
                            "sigma_cd hit its floor: the model can absorb Delta C_D in its latent states"});
  }
  r.map_seconds = Seconds(t0);
  r.x = x;
  r.cost = s.final_cost;
  r.converged = s.converged;
  r.termination = s.termination;
  r.solver_report = s.report;
  r.iterations = s.iterations;
  r.cd0 = m.Cd0(x.data());
  r.e = m.Oswald(x.data());
  r.k = m.K(x.data());
  r.thrust_factor = m.ThrustLevel(x.data());
  r.thrust_factor_sampled = m.thrust_level_block >= 0;
  if (m.has_idle_descent()) r.idle_thrust_level = m.IdleThrustLevel(x.data());
  r.idle_thrust_level_sampled = m.idle_level_block >= 0;
  r.rms_delta_cd = RmsDeltaCd(m, x.data());
  for (size_t f = 0; f < m.flights.size(); ++f) r.flight_mass_kg.push_back(m.MeanMass(x.data(), static_cast<int>(f)));
  if (!s.usable)
    r.warnings.push_back({FindingCode::kNoUsableSolution, "the solver returned no usable solution: " + s.termination});
  if (s.usable && !s.converged)
    r.warnings.push_back({FindingCode::kSolverNotConverged, "the solver stopped before convergence: " + s.termination});
  if (CostAbsurd(m, r.cost)) {  // never called converged, whatever the solver reports
    r.converged = false;
    r.termination += ", final cost not finite or absurd";
    r.warnings.push_back({FindingCode::kCostAbsurd, "the final cost " + std::to_string(r.cost) +
                                                        " is not finite or absurd for " + std::to_string(NumResiduals(m)) +
                                                        " residuals: the MAP point is no fit of these data",
                          "", {{"cost", r.cost}}});
  }
  if (!s.usable || !r.converged) {
    double c;
    if (!m.program.Cost(x.data(), &c))
      r.warnings.push_back({FindingCode::kLastPointNotEvaluable, "at the last point: " + FirstFailure(m, x.data())});
  }
  r.e_on_prior_bound = EOnBound(m, r.e).any();
  if (r.e_on_prior_bound)
    r.warnings.push_back({FindingCode::kEOnPriorBound, "e sits on a bound of its prior (" + std::to_string(r.e) +
                                                           "): the data do not identify it; its value and sd reflect the prior",
                          "e", {{"e", r.e}}});
  if (o.compute_covariance) {
    const auto tc = Clock::now();
    ComputeLaplace(m, x, o, &r);
    r.covariance_seconds = Seconds(tc);
    if (!r.laplace.ok)
      r.warnings.push_back({FindingCode::kLaplaceFailed, "Laplace approximation failed: " + r.laplace.message});
  }
  return r;
}

}  // namespace ste::fit
