// Parallel chain runner; see include/ste/mcmc/run.h.
#include "ste/mcmc/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "ste/mcmc/metropolis.h"
#include "ste/mcmc/nuts.h"
#include "ste/mcmc/rng.h"
#include "internal/threads.h"

namespace ste::mcmc {

bool SamplerOptions::Validate(std::string* why) const {
  auto fail = [why](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (chains < 1) return fail("SamplerOptions: chains = " + std::to_string(chains) + ", must be >= 1");
  if (warmup < 0) return fail("SamplerOptions: warmup = " + std::to_string(warmup) + ", must be >= 0");
  if (draws < 1) return fail("SamplerOptions: draws = " + std::to_string(draws) + ", must be >= 1");
  if (!(target_accept > 0.0 && target_accept < 1.0)) {
    return fail("SamplerOptions: target_accept = " + std::to_string(target_accept) + ", must be in (0, 1)");
  }
  if (max_depth < 1 || max_depth > 30) {
    return fail("SamplerOptions: max_depth = " + std::to_string(max_depth) + ", must be in [1, 30]");
  }
  if (metric != kDiag && metric != kDense) return fail("SamplerOptions: unknown metric");
  if (algorithm != kNuts && algorithm != kMetropolis) return fail("SamplerOptions: unknown algorithm");
  if (integrator != kLeapfrog && integrator != kGaussianSplit) return fail("SamplerOptions: unknown integrator");
  if (algorithm == kNuts && integrator == kGaussianSplit && metric == kDense) {
    return fail("SamplerOptions: the split integrator needs the diagonal metric");
  }
  if (!(init_jitter >= 0.0) || !std::isfinite(init_jitter)) {
    return fail("SamplerOptions: init_jitter = " + std::to_string(init_jitter) + ", must be finite and >= 0");
  }
  if (threads < 0) return fail("SamplerOptions: threads = " + std::to_string(threads) + ", must be >= 0");
  if (why) why->clear();
  return true;
}

const char* ToString(SamplerOptions::Metric metric) {
  return metric == SamplerOptions::kDense ? "dense_e" : "diag_e";
}
bool FromString(const std::string& s, SamplerOptions::Metric* metric) {
  if (s == "diag_e" || s == "diag") { *metric = SamplerOptions::kDiag; return true; }
  if (s == "dense_e" || s == "dense") { *metric = SamplerOptions::kDense; return true; }
  return false;
}
const char* ToString(SamplerOptions::Algorithm algorithm) {
  return algorithm == SamplerOptions::kMetropolis ? "metropolis" : "nuts";
}
bool FromString(const std::string& s, SamplerOptions::Algorithm* algorithm) {
  if (s == "nuts") { *algorithm = SamplerOptions::kNuts; return true; }
  if (s == "metropolis" || s == "rwm") { *algorithm = SamplerOptions::kMetropolis; return true; }
  return false;
}
const char* ToString(SamplerOptions::Integrator integrator) {
  return integrator == SamplerOptions::kGaussianSplit ? "split" : "leapfrog";
}
bool FromString(const std::string& s, SamplerOptions::Integrator* integrator) {
  if (s == "leapfrog") { *integrator = SamplerOptions::kLeapfrog; return true; }
  if (s == "split") { *integrator = SamplerOptions::kGaussianSplit; return true; }
  return false;
}
const char* ToString(Phase phase) { return phase == Phase::kWarmup ? "warmup" : "sampling"; }

Eigen::MatrixXd SampleResult::ParameterDraws(int index) const {
  if (chains.empty()) return {};
  Eigen::Index n = chains[0].draws.rows();
  for (const ChainResult& c : chains) n = std::min(n, c.draws.rows());
  Eigen::MatrixXd out(n, static_cast<Eigen::Index>(chains.size()));
  for (size_t c = 0; c < chains.size(); ++c) out.col(c) = chains[c].draws.col(index).head(n);
  return out;
}

int SampleResult::StatIndex(const std::string& name) const {
  for (size_t i = 0; i < stat_names.size(); ++i) {
    if (stat_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::MatrixXd SampleResult::StatDraws(const std::string& name) const {
  const int k = StatIndex(name);
  if (k < 0 || chains.empty()) return {};
  Eigen::Index n = chains[0].stats.rows();
  for (const ChainResult& c : chains) n = std::min(n, c.stats.rows());
  Eigen::MatrixXd out(n, static_cast<Eigen::Index>(chains.size()));
  for (size_t c = 0; c < chains.size(); ++c) out.col(c) = chains[c].stats.col(k).head(n);
  return out;
}

int SampleResult::TotalDivergent() const {
  int n = 0;
  for (const ChainResult& c : chains) n += c.num_divergent;
  return n;
}

namespace {

std::unique_ptr<Sampler> MakeSampler(const LogDensity& density, const SamplerOptions& options) {
  if (options.algorithm == SamplerOptions::kMetropolis) {
    return std::make_unique<MetropolisSampler>(density, MetropolisOptions{});
  }
  NutsOptions nuts;
  nuts.max_depth = options.max_depth;
  nuts.dense_metric = options.metric == SamplerOptions::kDense;
  nuts.integrator =
      options.integrator == SamplerOptions::kGaussianSplit ? NutsOptions::kGaussianSplit : NutsOptions::kLeapfrog;
  nuts.adapt_metric = options.adapt_metric;
  nuts.reference_tolerance = options.reference_tolerance;
  nuts.adaptation.target_accept = options.target_accept;
  return std::make_unique<NutsSampler>(density, nuts);
}

bool Usable(const Draw& d, bool with_gradient) {
  return std::isfinite(d.log_density) && d.theta.allFinite() && (!with_gradient || d.grad.allFinite());
}

void RunOneChain(const LogDensity& density, const Eigen::VectorXd& init, const SamplerOptions& options,
                 const ProgressCallback& progress, const std::atomic<bool>* stop_flag, const DrawRecorder* recorder,
                 ChainResult* out) {
  using Clock = std::chrono::steady_clock;
  const int dim = density.Dimension();
  const bool with_gradient = options.algorithm == SamplerOptions::kNuts;
  Rng rng = MakeChainRng(options.seed, out->chain_id);
  std::unique_ptr<Sampler> sampler = MakeSampler(density, options);
  const int num_stats = 1 + static_cast<int>(sampler->StatNames().size());
  int64_t init_evaluations = 0;

  // Jittered start.
  Draw draw;
  bool ok = false;
  for (int attempt = 0; attempt < 100 && !ok; ++attempt) {
    Eigen::VectorXd theta = init;
    for (int i = 0; i < dim; ++i) {
      const double half_width = options.init_jitter * std::max(1.0, std::abs(init[i]));
      theta[i] += Uniform(rng, -half_width, half_width);
    }
    draw = MakeDraw(density, theta, with_gradient);
    ++init_evaluations;
    ok = Usable(draw, with_gradient);
    if (options.init_jitter == 0.0) break;
  }
  if (!ok) {
    draw = MakeDraw(density, init, with_gradient);
    ++init_evaluations;
    ok = Usable(draw, with_gradient);
  }
  out->init = draw.theta;
  const int kept = recorder ? static_cast<int>(recorder->names.size()) : dim;
  out->draws.resize(0, kept);
  out->stats.resize(0, num_stats);
  if (!ok) {
    out->error = "chain " + std::to_string(out->chain_id) +
                 ": log density or gradient not finite at the initial point (tried 100 jittered points)";
    return;
  }

  const int total = options.warmup + options.draws;
  const int report_every = std::max(1, total / 100);
  auto stopped = [stop_flag]() { return stop_flag != nullptr && stop_flag->load(std::memory_order_relaxed); };

  // Warm-up.
  const Clock::time_point t0 = Clock::now();
  if (options.warmup > 0) {
    sampler->EngageAdaptation(options.warmup, draw, rng);
  } else if (auto* nuts = dynamic_cast<NutsSampler*>(sampler.get())) {
    nuts->InitStepSize(draw, rng);
  }
  for (int it = 0; it < options.warmup; ++it) {
    if (stopped()) { out->interrupted = true; break; }
    sampler->Transition(draw, rng);
    if (sampler->LastDivergent()) ++out->num_divergent_warmup;
    ++out->num_warmup_done;
    if (progress && ((it + 1) % report_every == 0 || it + 1 == options.warmup)) {
      progress(out->chain_id, it + 1, total, Phase::kWarmup);
    }
  }
  sampler->DisengageAdaptation();
  out->adaptation = sampler->Adaptation();
  const Clock::time_point t1 = Clock::now();
  out->warmup_seconds = std::chrono::duration<double>(t1 - t0).count();

  // Sampling.
  out->draws.resize(options.draws, kept);
  out->stats.resize(options.draws, num_stats);
  Eigen::VectorXd record(kept);
  int done = 0;
  if (!out->interrupted) {
    for (int it = 0; it < options.draws; ++it) {
      if (stopped()) { out->interrupted = true; break; }
      sampler->Transition(draw, rng);
      if (recorder) {
        recorder->record(draw.theta, &record);
        out->draws.row(it) = record.transpose();
      } else {
        out->draws.row(it) = draw.theta.transpose();
      }
      out->stats(it, 0) = draw.log_density;
      const std::vector<double> s = sampler->Stats();
      for (int k = 0; k + 1 < num_stats; ++k) out->stats(it, k + 1) = s[k];
      if (sampler->LastDivergent()) ++out->num_divergent;
      if (sampler->LastHitMaxDepth()) ++out->num_max_depth;
      ++done;
      const int iteration = options.warmup + it + 1;
      if (progress && (iteration % report_every == 0 || it + 1 == options.draws)) {
        progress(out->chain_id, iteration, total, Phase::kSampling);
      }
    }
  }
  out->num_draws_done = done;
  if (done < options.draws) {
    out->draws.conservativeResize(done, kept);
    out->stats.conservativeResize(done, num_stats);
  }
  out->sampling_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  out->num_evaluations = sampler->NumEvaluations() + init_evaluations;
}

// Chains stopped at different iterations are cut to the shortest one (chains
// that failed have no draws and do not count), and the per-chain counters are
// recounted over what is kept, so that they agree with the draws written.
void CutToShortestChain(SampleResult* result) {
  Eigen::Index n = -1;
  for (const ChainResult& c : result->chains)
    if (c.error.empty()) n = n < 0 ? c.draws.rows() : std::min(n, c.draws.rows());
  if (n < 0) return;
  const int i_div = result->StatIndex("divergent__"), i_depth = result->StatIndex("treedepth__");
  for (ChainResult& c : result->chains) {
    if (c.draws.rows() <= n) continue;
    c.draws.conservativeResize(n, c.draws.cols());
    c.stats.conservativeResize(n, c.stats.cols());
    if (i_div >= 0) c.num_divergent = static_cast<int>((c.stats.col(i_div).array() != 0.0).count());
    if (i_depth >= 0)
      c.num_max_depth =
          static_cast<int>((c.stats.col(i_depth).array() >= result->options.max_depth).count());
  }
}

}  // namespace

SampleResult RunChains(const LogDensity& density, const Eigen::VectorXd& init_unconstrained,
                       const SamplerOptions& options, const ProgressCallback& progress,
                       const std::atomic<bool>* stop_flag, const DrawRecorder* recorder) {
  std::string why;
  if (!options.Validate(&why)) throw std::invalid_argument("RunChains: " + why);
  if (init_unconstrained.size() != density.Dimension()) {
    throw std::invalid_argument("RunChains: init_unconstrained has size " +
                                std::to_string(init_unconstrained.size()) + ", density.Dimension() = " +
                                std::to_string(density.Dimension()));
  }
  SampleResult result;
  result.options = options;
  if (recorder && !recorder->record) throw std::invalid_argument("RunChains: the recorder has no record function");
  result.parameter_names = recorder ? recorder->names : density.ParameterNames();
  result.stat_names.push_back("lp__");
  {
    std::unique_ptr<Sampler> probe = MakeSampler(density, options);  // throws on a bad density
    for (const std::string& s : probe->StatNames()) result.stat_names.push_back(s);
  }
  result.chains.resize(options.chains);
  for (int c = 0; c < options.chains; ++c) result.chains[c].chain_id = c;

  int num_threads = options.threads;
  if (num_threads == 0) num_threads = options.chains;
  num_threads = std::min(num_threads, options.chains);

  std::atomic<int> next_chain{0};
  auto worker = [&]() {
    for (int c = next_chain.fetch_add(1); c < options.chains; c = next_chain.fetch_add(1)) {
      ChainResult& out = result.chains[c];
      try {
        RunOneChain(density, init_unconstrained, options, progress, stop_flag, recorder, &out);
      } catch (const std::exception& e) {
        out.error = std::string("chain ") + std::to_string(c) + ": " + e.what();
      }
    }
  };
  internal::RunOnThreads(num_threads, worker);  // chains are seeded by index: the same draws on fewer threads
  for (const ChainResult& c : result.chains) result.interrupted = result.interrupted || c.interrupted;
  if (result.interrupted) CutToShortestChain(&result);
  return result;
}

}  // namespace ste::mcmc
