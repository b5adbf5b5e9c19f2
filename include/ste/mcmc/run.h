// Runs several MCMC chains in parallel and collects draws, per-draw statistics
// and warm-up results.
//
// Reproducibility: chain c uses Rng MakeChainRng(seed, c) for its initial
// jitter and all its transitions and nothing else, so the draws are
// bit-identical whatever `threads` is (a pool of workers takes chains in order).
//
// Initial points: chain c starts at init_unconstrained + jitter with jitter_i
// uniform on [-j_i, j_i], j_i = init_jitter * max(1, |init_i|), i.e. +-10% of
// the value (or +-0.1 absolute near 0) with the default init_jitter = 0.1. If
// the jittered point has a non-finite log density or gradient, up to 100 new
// jitters are tried, then the un-jittered point; if that also fails the chain
// reports `error` and no draws. init_jitter = 0 starts all chains at init.
//
// Example:
//   ste::mcmc::SamplerOptions opts;  opts.seed = 7;
//   std::string why;
//   if (!opts.Validate(&why)) { ... }
//   ste::mcmc::SampleResult r = ste::mcmc::RunChains(density, theta0, opts, nullptr, nullptr);
//   Eigen::MatrixXd x0 = r.ParameterDraws(0);   // draws x chains, for diagnostics.h
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ste/mcmc/log_density.h"
#include "ste/mcmc/sampler.h"

namespace ste::mcmc {

struct SamplerOptions {
  enum Metric { kDiag, kDense };
  enum Algorithm { kNuts, kMetropolis };
  enum Integrator { kLeapfrog, kGaussianSplit };  // NUTS only, see nuts.h

  int chains = 4;
  int warmup = 500;
  int draws = 2000;
  double target_accept = 0.8;  // NUTS dual-averaging target (Metropolis uses 0.234)
  int max_depth = 10;
  Metric metric = kDiag;
  Algorithm algorithm = kNuts;
  // Split HMC by default: the fit samples a Laplace-whitened posterior, close to
  // the Gaussian the split integrator rotates exactly (nuts.h). kLeapfrog for a
  // target far from Gaussian, and with the dense metric.
  Integrator integrator = kGaussianSplit;
  bool adapt_metric = true;  // NUTS: learn the metric in warm-up (see NutsOptions)
  double reference_tolerance = 0.0;  // NUTS split: see NutsOptions
  uint64_t seed = 20240101;
  double init_jitter = 0.1;  // relative half-width, see the header comment
  // 0 = one thread per chain: chains differ in cost (one that adapted a smaller
  // step takes twice the leapfrogs), and with fewer threads than chains a pool
  // idles behind the slowest; the OS shares the cores among all of them instead.
  int threads = 0;
  int gradient_threads = 1;  // threads inside one chain's gradient, where the target supports it

  // True if usable; otherwise false with the reason in *why (may be null).
  bool Validate(std::string* why) const;
};

const char* ToString(SamplerOptions::Metric metric);        // "diag_e", "dense_e"
bool FromString(const std::string& s, SamplerOptions::Metric* metric);
const char* ToString(SamplerOptions::Algorithm algorithm);  // "nuts", "metropolis"
bool FromString(const std::string& s, SamplerOptions::Algorithm* algorithm);
const char* ToString(SamplerOptions::Integrator integrator);  // "leapfrog", "split"
bool FromString(const std::string& s, SamplerOptions::Integrator* integrator);

enum class Phase { kWarmup, kSampling };
const char* ToString(Phase phase);

// Called from the worker threads (must be thread-safe) at most about 100 times
// per chain plus once at the end of each phase. iteration is 1-based over
// warmup + draws; total = warmup + draws.
using ProgressCallback = std::function<void(int chain, int iteration, int total, Phase phase)>;

// What is kept of each draw when not the whole unconstrained vector: a model
// with tens of thousands of latent states would need gigabytes for them
// (chains x draws x dimension doubles), while its summaries need a few hundred
// quantities. `record` writes draw theta's names.size() kept
// values into *out (sized already); it is called from the chains' threads and
// must be thread-safe.
struct DrawRecorder {
  std::vector<std::string> names;
  std::function<void(const Eigen::VectorXd& theta, Eigen::VectorXd* out)> record;
};

struct ChainResult {
  int chain_id = 0;
  Eigen::VectorXd init;           // jittered starting point (unconstrained)
  Eigen::MatrixXd draws;          // num_draws x dim, unconstrained (or x recorder names, see RunChains)
  Eigen::MatrixXd stats;          // num_draws x stat_names.size(); column 0 is lp__
  AdaptationInfo adaptation;      // final step size and inverse metric
  int num_divergent_warmup = 0;
  int num_divergent = 0;          // during sampling
  int num_max_depth = 0;          // sampling transitions that hit max_depth
  int num_warmup_done = 0;        // warm-up iterations completed
  int num_draws_done = 0;         // sampling draws completed, before an interrupted run's cut (RunChains)
  double warmup_seconds = 0.0;
  double sampling_seconds = 0.0;
  int64_t num_evaluations = 0;    // density (+gradient for NUTS) evaluations
  bool interrupted = false;
  std::string error;              // empty on success
};

struct SampleResult {
  std::vector<std::string> parameter_names;  // the density's, or the recorder's names
  std::vector<std::string> stat_names;  // "lp__", then the sampler's
  std::vector<ChainResult> chains;
  SamplerOptions options;
  bool interrupted = false;

  // Draws of parameter `index` as (min draws over chains) x chains.
  Eigen::MatrixXd ParameterDraws(int index) const;
  // Same for a statistic column by name ("energy__", "lp__"); empty if absent.
  Eigen::MatrixXd StatDraws(const std::string& name) const;
  int StatIndex(const std::string& name) const;  // -1 if absent
  int TotalDivergent() const;
};

// @param density            target; Evaluate must be thread-safe.
// @param init_unconstrained starting point, size density.Dimension().
// @param progress           may be empty.
// @param stop_flag          may be null; when it becomes true every chain stops
//                           after its current iteration, and every chain is cut
//                           to the draws all chains completed (the shortest
//                           chain without an error), so that the chains stay of
//                           equal length, as readers of several chains require;
//                           num_draws_done keeps what each had.
// @param recorder           may be null (the draws are the unconstrained vectors);
//                           otherwise each chain's draws hold recorder->record of
//                           every draw, and parameter_names are recorder->names.
// @throw std::invalid_argument if options.Validate() fails or the init size is wrong.
SampleResult RunChains(const LogDensity& density, const Eigen::VectorXd& init_unconstrained,
                       const SamplerOptions& options, const ProgressCallback& progress,
                       const std::atomic<bool>* stop_flag, const DrawRecorder* recorder = nullptr);

}  // namespace ste::mcmc
