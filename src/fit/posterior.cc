#include "ste/fit/posterior.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <sstream>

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

void CheckSummary(const diagnostics::ParameterSummary& s, std::vector<std::string>* w) {
  if (std::isfinite(s.rhat) && s.rhat > 1.01)
    w->push_back(s.name + ": R-hat " + Fmt(s.rhat) + " > 1.01 (chains disagree; run longer or reparameterise)");
  if (std::isfinite(s.ess_bulk) && s.ess_bulk < 400) w->push_back(s.name + ": bulk ESS " + Fmt(s.ess_bulk, 3) + " < 400");
  if (std::isfinite(s.ess_tail) && s.ess_tail < 400) w->push_back(s.name + ": tail ESS " + Fmt(s.ess_tail, 3) + " < 400");
  if (!std::isfinite(s.rhat)) w->push_back(s.name + ": R-hat not available (constant or non-finite draws)");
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

// The conditional mode of every other parameter with e fixed at e_value,
// started from x (a local solve). Returns false if the solve gives no finite point.
bool ConditionalModeAtE(const model::SteModel& m, const std::vector<double>& x, double e_value,
                        std::vector<double>* out) {
  model::SteModel c = m;
  const int e_at = c.program.block(c.polar_block).offset + 1;
  c.program.mutable_initial() = x;
  c.program.mutable_initial()[e_at] = e_value;
  c.program.SetElementConstant(c.polar_block, 1);
  MapOptions o;
  o.global_start = GlobalStart::kNever;
  o.compute_covariance = false;
  MapResult r = FitMap(c, o);
  if (r.x.size() != x.size()) return false;
  for (double v : r.x)
    if (!std::isfinite(v)) return false;
  r.x[e_at] = e_value;
  *out = std::move(r.x);
  return true;
}

namespace {

// Which blocks are local to a step (the latent states, per-step masses);
// every other block holds global parameters (C_D0, e, masses, effects).
std::vector<bool> StepLocalBlocks(const model::SteModel& m) {
  std::vector<bool> local(m.program.blocks().size(), false);
  for (const model::FlightLayout& l : m.layout) {
    for (int b : l.state_blocks) local[b] = true;
    for (int b : l.step_mass_blocks) local[b] = true;
  }
  return local;
}

// C_D0 below 1 % of its prior mean: on its bound for the whitening, the shear
// and the choice of its transform.
bool Cd0OnItsBound(const model::SteModel& m, double cd0) { return cd0 < 0.01 * m.options.cd0_prior_mean; }

// Whether a global parameter other than e (C_D0, a mass, an effect parameter)
// sits on a bound at x: C_D0 below 1 % of its prior mean, anything else within
// 1e-4 of its range of a bound. There the unconstrained image is far out in a
// flat tail (C_D0 = 1e-9 is u = -21 under exp, -14 under the softplus) and its
// curvature says nothing about the posterior, so neither the whitening nor the
// shear may be built on such a point.
bool GlobalOnABound(const model::SteModel& m, const std::vector<double>& x) {
  if (Cd0OnItsBound(m, m.Cd0(x.data()))) return true;
  const std::vector<bool> local = StepLocalBlocks(m);
  for (size_t b = 0; b < m.program.blocks().size(); ++b) {
    if (local[b] || static_cast<int>(b) == m.polar_block) continue;
    const model::ParameterBlock& blk = m.program.block(static_cast<int>(b));
    for (int i = 0; i < blk.size; ++i) {
      const double lo = blk.lower[i], hi = blk.upper[i], v = x[blk.offset + i];
      if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
      const double w = 1e-4 * (hi - lo);
      if (v < lo + w || v > hi - w) return true;
    }
  }
  return false;
}

}  // namespace

// Where the Laplace whitening is centred. e is prior-dominated and the MAP
// often lies on a bound of its prior, where the Gauss-Newton curvature of the
// unconstrained e describes the posterior's bulk badly (measured on 5 simulated
// B744 climbs: step size 0.065 instead of 0.12, 63 leapfrogs per draw instead of
// 31, bulk ESS of e 68 instead of 185). Within 5 % of a bound, the centre is the
// conditional mode with e at its prior's midpoint instead, unless that puts
// another global parameter on a bound (GlobalOnABound).
std::vector<double> WhiteningCentre(const model::SteModel& m, const std::vector<double>& x_map) {
  if (m.options.kind != model::ModelKind::kKinematic) return x_map;
  const double lo = m.options.e_min, hi = m.options.e_max, e = m.Oswald(x_map.data());
  if (std::min(e - lo, hi - e) > 0.05 * (hi - lo)) return x_map;
  std::vector<double> x;
  return ConditionalModeAtE(m, x_map, 0.5 * (lo + hi), &x) && !GlobalOnABound(m, x) ? x : x_map;
}

void SetShearAlongE(const model::SteModel& m, const std::vector<double>& centre, model::SteLogDensity* target) {
  if (m.options.kind != model::ModelKind::kKinematic) return;
  // The latent states are left out: their paths move by fractions of their
  // sd, and the solver's round-off in 2 x steps paths costs more than it gains
  // (measured: 130 Hessian eigenvalues off 1 instead of 2-3).
  const std::vector<bool> local = StepLocalBlocks(m);
  const int e_at = target->e_index();
  std::vector<int> params;
  for (size_t b = 0; b < m.program.blocks().size(); ++b) {
    if (local[b]) continue;
    const model::ParameterBlock& blk = m.program.block(static_cast<int>(b));
    for (int i = 0; i < blk.size; ++i)
      if (blk.offset + i != e_at) params.push_back(blk.offset + i);
  }
  const mcmc::Bijection& te = target->transform(e_at);
  std::vector<double> knots;
  for (int k = -3; k <= 3; ++k) knots.push_back(k);
  std::vector<std::vector<double>> shifts(params.size(), std::vector<double>(knots.size()));
  // From the centre outwards in both directions, each solve warm-started.
  const int mid = 3;
  for (int dir : {-1, 1}) {
    std::vector<double> x = centre;
    for (int k = dir < 0 ? mid : mid + 1; k >= 0 && k < static_cast<int>(knots.size()); k += dir) {
      std::vector<double> xk;
      if (!ConditionalModeAtE(m, x, te.Value(knots[k]), &xk) || GlobalOnABound(m, xk)) return;
      const Eigen::VectorXd u = target->ToUnconstrained(xk, 1e-9);
      for (size_t j = 0; j < params.size(); ++j) shifts[j][k] = u[params[j]];
      x = std::move(xk);
    }
  }
  target->SetShearAlongE(params, knots, shifts);
}

model::Cd0Transform Cd0TransformFor(const model::SteModel& m, const MapResult& map) {
  const double cd0 = map.cd0, sd = map.laplace.cd0_sd;
  const bool piled = std::isnan(cd0) || Cd0OnItsBound(m, cd0) || !(sd > 0.0) || cd0 < 3.0 * sd;
  return piled ? model::Cd0Transform::kSoftplus : model::Cd0Transform::kLog;
}

Posterior SamplePosterior(const model::SteModel& m_in, const MapResult& map, const mcmc::SamplerOptions& options,
                          const mcmc::ProgressCallback& progress, const std::atomic<bool>* stop,
                          bool reparameterise) {
  const auto t0 = std::chrono::steady_clock::now();
  Posterior p;
  // The paper's model is sampled with z = Delta C_D / sigma_cd in place of a.
  const bool delta = reparameterise && m_in.options.kind == model::ModelKind::kPaper;
  std::vector<double> x_start = reparameterise ? WhiteningCentre(m_in, map.x) : map.x;
  model::SteModel delta_model;
  if (delta) delta_model = DeltaModel(m_in, map.x, &x_start);
  const model::SteModel& m = delta ? delta_model : m_in;
  p.cd0_transform = reparameterise ? Cd0TransformFor(m_in, map) : model::Cd0Transform::kLog;
  model::SteLogDensity target(m, p.cd0_transform);
  target.SetGradientThreads(options.gradient_threads);
  if (reparameterise) SetShearAlongE(m, x_start, &target);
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
    const int n = static_cast<int>(chain.draws.rows());
    n_min = n_min < 0 ? n : std::min(n_min, n);
  }
  p.draws_per_chain = std::max(n_min, 0);

  // Per-chain diagnostics.
  const int i_leap = p.raw.StatIndex("n_leapfrog__"), i_acc = p.raw.StatIndex("accept_stat__");
  const Eigen::MatrixXd energy = p.raw.StatDraws("energy__");
  const Eigen::VectorXd bfmi = energy.size() ? diagnostics::Ebfmi(energy) : Eigen::VectorXd();
  for (size_t c = 0; c < p.raw.chains.size(); ++c) {
    const auto& ch = p.raw.chains[c];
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
    p.chains.push_back(d);
  }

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

  // Warnings.
  for (const auto* s : {&p.cd0, &p.e, &p.k}) CheckSummary(*s, &p.warnings);
  for (const auto& s : p.flight_mass) CheckSummary(s, &p.warnings);
  int div = 0, depth = 0;
  for (const auto& d : p.chains) {
    div += d.divergences;
    depth += d.max_depth_hits;
    if (std::isfinite(d.ebfmi) && d.ebfmi < 0.3)
      p.warnings.push_back("E-BFMI " + Fmt(d.ebfmi, 3) + " < 0.3 in a chain: the energy is poorly explored");
    if (!d.error.empty()) p.warnings.push_back("a chain failed: " + d.error);
  }
  if (div) p.warnings.push_back(std::to_string(div) + " divergent transitions after warm-up: the posterior has regions "
                                "the sampler cannot follow; results may be biased");
  if (depth) p.warnings.push_back(std::to_string(depth) + " transitions hit the maximum tree depth " +
                                  std::to_string(options.max_depth));
  if (n >= 4) {
    const double e_near = ShareNearBound(Column(p.values, 1, n), m.options.e_min, m.options.e_max);
    if (e_near > 0.1)
      p.warnings.push_back("e piles against a bound of its prior (" + Fmt(100 * e_near, 3) +
                           " % of draws within 1 % of it): the data do not identify e");
    if (std::isfinite(p.cd0.q05) && p.cd0.q05 < 1e-3)
      p.warnings.push_back("C_D0 piles against 0 (5 % quantile " + Fmt(p.cd0.q05, 3) +
                           "): the data imply less drag than the thrust model allows; see the sim-to-real gap "
                           "(wind, thrust setting, mass)");
    const aircraft::MassPrior mp = m.aircraft.mass_prior();
    for (int f = 0; f < nf; ++f) {
      const double near = ShareNearBound(Column(p.values, 3 + f, n), mp.lower_kg, mp.upper_kg);
      if (near > 0.1)
        p.warnings.push_back("mass of flight " + std::to_string(f + 1) + " piles against the OEW/MTOW bound (" +
                             Fmt(100 * near, 3) + " % of draws)");
    }
  }
  if (p.interrupted) p.warnings.push_back("sampling was interrupted: summaries use the draws made so far");
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

mcmc::StanCsvChain PosteriorStanCsv(const Posterior& p, int chain, const std::string& model_name) {
  mcmc::StanCsvChain csv = mcmc::MakeStanCsvChain(p.raw, chain, model_name);
  // Keep the sampler's columns (lp__ and the __ statistics), replace the
  // unconstrained parameters by the constrained quantities.
  const int n_stats = static_cast<int>(p.raw.stat_names.size());
  const Eigen::MatrixXd& v = p.values[chain];
  Eigen::MatrixXd values(v.rows(), n_stats + v.cols());
  values.leftCols(n_stats) = csv.values.leftCols(n_stats).topRows(v.rows());
  values.rightCols(v.cols()) = v;
  std::vector<std::string> names(csv.column_names.begin(), csv.column_names.begin() + n_stats);
  for (const auto& nm : p.names) names.push_back(mcmc::StanColumnName(nm));
  csv.column_names = std::move(names);
  csv.values = std::move(values);
  csv.num_samples = static_cast<int>(v.rows());
  return csv;
}

}  // namespace ste::fit
