// Same seed -> bit-identical chains whatever the thread count; interruption and progress.
#include <atomic>
#include <cmath>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mcmc_test_targets.h"
#include "ste/mcmc/rng.h"
#include "ste/mcmc/run.h"
#include "thread_limit.h"

namespace ste::mcmc {
namespace {

SamplerOptions Small(uint64_t seed, int threads, SamplerOptions::Algorithm algorithm) {
  SamplerOptions o;
  o.chains = 4;
  o.warmup = 150;
  o.draws = 200;
  o.seed = seed;
  o.threads = threads;
  o.algorithm = algorithm;
  o.integrator = SamplerOptions::kLeapfrog;
  return o;
}

void ExpectIdentical(const SampleResult& a, const SampleResult& b) {
  ASSERT_EQ(a.chains.size(), b.chains.size());
  for (size_t c = 0; c < a.chains.size(); ++c) {
    const ChainResult& x = a.chains[c];
    const ChainResult& y = b.chains[c];
    ASSERT_EQ(x.draws.rows(), y.draws.rows());
    // Bitwise equality (operator== on Eigen compares exactly).
    EXPECT_TRUE(x.draws == y.draws) << "chain " << c;
    EXPECT_TRUE(x.stats == y.stats) << "chain " << c;
    EXPECT_TRUE(x.init == y.init);
    EXPECT_EQ(x.adaptation.step_size, y.adaptation.step_size);
    EXPECT_EQ(x.num_evaluations, y.num_evaluations);
  }
}

class Reproducible : public ::testing::TestWithParam<SamplerOptions::Algorithm> {};

TEST_P(Reproducible, SameSeedSameDrawsForOneTwoOrOneThreadPerChain) {
  Eigen::MatrixXd cov(3, 3);
  cov << 1, 0.5, 0.2, 0.5, 2, 0.3, 0.2, 0.3, 0.7;
  testing::Gaussian target(Eigen::VectorXd::Ones(3), cov);
  const Eigen::VectorXd init = Eigen::VectorXd::Zero(3);
  const SampleResult one = RunChains(target, init, Small(99, 1, GetParam()), nullptr, nullptr);
  const SampleResult two = RunChains(target, init, Small(99, 2, GetParam()), nullptr, nullptr);
  const SampleResult again = RunChains(target, init, Small(99, 2, GetParam()), nullptr, nullptr);
  const SampleResult per_chain = RunChains(target, init, Small(99, 0, GetParam()), nullptr, nullptr);
  ExpectIdentical(one, two);
  ExpectIdentical(two, again);
  ExpectIdentical(one, per_chain);
  // Chains differ from each other and a different seed gives different draws.
  EXPECT_FALSE(one.chains[0].draws == one.chains[1].draws);
  const SampleResult other = RunChains(target, init, Small(100, 2, GetParam()), nullptr, nullptr);
  for (size_t c = 0; c < 4; ++c) EXPECT_FALSE(other.chains[c].draws == one.chains[c].draws) << c;
}

// Chain threads the system refuses (a memory limit) are no error: the calling
// thread runs the chains, with the same draws (each chain is seeded by its index).
TEST(Reproducible, ChainsTheSystemGivesNoThreadForRunOnTheCallerWithTheSameDraws) {
  Eigen::MatrixXd cov(3, 3);
  cov << 1, 0.5, 0.2, 0.5, 2, 0.3, 0.2, 0.3, 0.7;
  testing::Gaussian target(Eigen::VectorXd::Ones(3), cov);
  const Eigen::VectorXd init = Eigen::VectorXd::Zero(3);
  const SampleResult threaded = RunChains(target, init, Small(7, 4, SamplerOptions::kNuts), nullptr, nullptr);
  SampleResult refused;
  {
    test::RefuseNewThreads refuse;
    if (!refuse.ok()) GTEST_SKIP() << "cannot set the default thread stack size here";
    refused = RunChains(target, init, Small(7, 4, SamplerOptions::kNuts), nullptr, nullptr);
  }
  for (const ChainResult& c : refused.chains) EXPECT_TRUE(c.error.empty()) << c.error;
  ExpectIdentical(threaded, refused);
}

// A recorder keeps f(theta) of each draw in place of theta, and only that: the
// chain itself (statistics, step size, evaluations) is the same as without it.
TEST(Recorder, KeepsItsQuantitiesOfTheSameChain) {
  Eigen::MatrixXd cov(3, 3);
  cov << 1, 0.5, 0.2, 0.5, 2, 0.3, 0.2, 0.3, 0.7;
  testing::Gaussian target(Eigen::VectorXd::Ones(3), cov);
  const Eigen::VectorXd init = Eigen::VectorXd::Zero(3);
  DrawRecorder recorder;
  recorder.names = {"sum", "exp_x2"};
  recorder.record = [](const Eigen::VectorXd& theta, Eigen::VectorXd* out) {
    (*out)[0] = theta.sum();
    (*out)[1] = std::exp(theta[2]);
  };
  const SampleResult full = RunChains(target, init, Small(7, 2, SamplerOptions::kNuts), nullptr, nullptr);
  const SampleResult kept = RunChains(target, init, Small(7, 2, SamplerOptions::kNuts), nullptr, nullptr, &recorder);
  EXPECT_EQ(kept.parameter_names, recorder.names);
  ASSERT_EQ(kept.chains.size(), full.chains.size());
  for (size_t c = 0; c < full.chains.size(); ++c) {
    const ChainResult& f = full.chains[c];
    const ChainResult& k = kept.chains[c];
    ASSERT_EQ(k.draws.rows(), f.draws.rows());
    ASSERT_EQ(k.draws.cols(), 2);
    EXPECT_TRUE(k.stats == f.stats) << "chain " << c;
    EXPECT_EQ(k.num_evaluations, f.num_evaluations);
    for (Eigen::Index i = 0; i < f.draws.rows(); ++i) {
      EXPECT_EQ(k.draws(i, 0), f.draws.row(i).sum());
      EXPECT_EQ(k.draws(i, 1), std::exp(f.draws(i, 2)));
    }
  }
  DrawRecorder empty;
  empty.names = {"x"};
  EXPECT_THROW(RunChains(target, init, Small(7, 2, SamplerOptions::kNuts), nullptr, nullptr, &empty),
               std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, Reproducible,
                         ::testing::Values(SamplerOptions::kNuts, SamplerOptions::kMetropolis),
                         [](const ::testing::TestParamInfo<SamplerOptions::Algorithm>& p) {
                           return std::string(ToString(p.param));
                         });

TEST(Rng, ChainSeedsAreDistinctAndStable) {
  EXPECT_NE(ChainSeed(1, 0), ChainSeed(1, 1));
  EXPECT_NE(ChainSeed(1, 0), ChainSeed(2, 0));
  EXPECT_EQ(ChainSeed(7, 3), ChainSeed(7, 3));
  Rng rng = MakeChainRng(5, 0);
  double sum = 0, sum2 = 0, umin = 1, umax = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = StdNormal(rng);
    sum += z;
    sum2 += z * z;
    const double u = Uniform01(rng);
    umin = std::min(umin, u);
    umax = std::max(umax, u);
  }
  // Mean within 4 standard errors of 0, variance within 4 of 1 (sd of z^2 mean = sqrt(2/n)).
  EXPECT_LT(std::abs(sum / n), 4.0 / std::sqrt(n));
  EXPECT_LT(std::abs(sum2 / n - 1.0), 4.0 * std::sqrt(2.0 / n));
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
}

// The default (threads = 0) runs every chain at once: each chain's first
// evaluation waits until all chains have made theirs, which with fewer
// threads than chains never happens (the wait gives up after 10 s).
class WaitsForAllChains : public LogDensity {
 public:
  explicit WaitsForAllChains(int chains) : chains_(chains) {}
  int Dimension() const override { return 1; }
  double Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* grad) const override {
    thread_local const WaitsForAllChains* seen = nullptr;
    if (seen != this) {
      seen = this;
      ++arrived_;
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (arrived_.load() < chains_ && std::chrono::steady_clock::now() < until) std::this_thread::yield();
      if (arrived_.load() >= chains_) ++met_;
    }
    if (grad) *grad = -x;
    return -0.5 * x.squaredNorm();
  }
  int met() const { return met_.load(); }

 private:
  int chains_;
  mutable std::atomic<int> arrived_{0}, met_{0};
};

TEST(RunChains, DefaultRunsOneThreadPerChain) {
  SamplerOptions o = Small(5, 0, SamplerOptions::kNuts);
  o.warmup = 20;
  o.draws = 20;
  WaitsForAllChains target(o.chains);
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(1), o, nullptr, nullptr);
  for (const ChainResult& c : r.chains) EXPECT_EQ(c.draws.rows(), o.draws);
  EXPECT_EQ(target.met(), o.chains);
}

TEST(RunChains, StopFlagInterruptsAndKeepsDraws) {
  testing::DiagNormal target(Eigen::VectorXd::Ones(4));
  SamplerOptions o = Small(3, 2, SamplerOptions::kNuts);
  std::atomic<bool> stop{false};
  // Stop once any chain reports a sampling iteration past the middle.
  ProgressCallback progress = [&](int chain, int iteration, int total, Phase phase) {
    if (phase == Phase::kSampling && iteration >= o.warmup + o.draws / 2) stop = true;
  };
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(4), o, progress, &stop);
  EXPECT_TRUE(r.interrupted);
  bool some_short = false;
  for (const ChainResult& c : r.chains) {
    EXPECT_LE(c.draws.rows(), o.draws);
    EXPECT_EQ(c.draws.rows(), c.stats.rows());
    EXPECT_TRUE(c.draws.allFinite());
    some_short = some_short || c.draws.rows() < o.draws;
  }
  EXPECT_TRUE(some_short);
  std::atomic<bool> stop_now{true};
  const SampleResult none = RunChains(target, Eigen::VectorXd::Zero(4), o, nullptr, &stop_now);
  EXPECT_TRUE(none.interrupted);
  for (const ChainResult& c : none.chains) {
    EXPECT_EQ(c.draws.rows(), 0);
    EXPECT_EQ(c.num_warmup_done, 0);
  }
}

// Chains stopped at different iterations are cut to the shortest, so that
// readers of several chains (ArviZ, cmdstanpy) take them. One thread runs the
// chains in turn: chain 0 completes, chain 1 is stopped a few draws in.
TEST(RunChains, InterruptedChainsAreCutToTheShortest) {
  testing::DiagNormal target(Eigen::VectorXd::Ones(3));
  SamplerOptions o = Small(8, 1, SamplerOptions::kNuts);
  o.chains = 2;
  o.draws = 400;
  std::atomic<bool> stop{false};
  ProgressCallback progress = [&](int chain, int iteration, int, Phase phase) {
    if (chain == 1 && phase == Phase::kSampling && iteration >= o.warmup + 20) stop = true;
  };
  const SampleResult r = RunChains(target, Eigen::VectorXd::Zero(3), o, progress, &stop);
  ASSERT_TRUE(r.interrupted);
  ASSERT_EQ(r.chains.size(), 2u);
  EXPECT_EQ(r.chains[0].num_draws_done, o.draws);
  const int kept = r.chains[1].num_draws_done;
  EXPECT_GE(kept, 20);
  EXPECT_LT(kept, o.draws);
  for (const ChainResult& c : r.chains) {
    EXPECT_EQ(c.draws.rows(), kept);
    EXPECT_EQ(c.stats.rows(), kept);
  }
  // The counters describe the draws kept.
  const int i_div = r.StatIndex("divergent__");
  ASSERT_GE(i_div, 0);
  EXPECT_EQ(r.chains[0].num_divergent, static_cast<int>((r.chains[0].stats.col(i_div).array() != 0).count()));
  // Chain 0's kept draws are its first ones: the same as in an uninterrupted run.
  const SampleResult full = RunChains(target, Eigen::VectorXd::Zero(3), o, nullptr, nullptr);
  EXPECT_TRUE(full.chains[0].draws.topRows(kept) == r.chains[0].draws);
}

TEST(RunChains, ProgressIsThrottledAndComplete) {
  testing::DiagNormal target(Eigen::VectorXd::Ones(2));
  SamplerOptions o = Small(4, 2, SamplerOptions::kNuts);
  o.warmup = 300;
  o.draws = 700;
  std::mutex mu;
  std::vector<int> calls(o.chains, 0), last(o.chains, 0);
  bool monotone = true;
  ProgressCallback progress = [&](int chain, int iteration, int total, Phase phase) {
    std::lock_guard<std::mutex> lock(mu);
    EXPECT_EQ(total, 1000);
    EXPECT_EQ(phase == Phase::kWarmup, iteration <= o.warmup);
    monotone = monotone && iteration > last[chain];
    last[chain] = iteration;
    ++calls[chain];
  };
  RunChains(target, Eigen::VectorXd::Zero(2), o, progress, nullptr);
  EXPECT_TRUE(monotone);
  for (int c = 0; c < o.chains; ++c) {
    EXPECT_EQ(last[c], 1000);
    EXPECT_LE(calls[c], 102);
    EXPECT_GE(calls[c], 90);
  }
}

TEST(RunChains, ValidatesOptionsAndInit) {
  SamplerOptions o;
  std::string why;
  EXPECT_TRUE(o.Validate(&why)) << why;
  o.chains = 0;
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_NE(why.find("chains"), std::string::npos);
  o = SamplerOptions();
  o.target_accept = 1.0;
  EXPECT_FALSE(o.Validate(&why));
  testing::DiagNormal target(Eigen::VectorXd::Ones(2));
  EXPECT_THROW(RunChains(target, Eigen::VectorXd::Zero(2), o, nullptr, nullptr), std::invalid_argument);
  EXPECT_THROW(RunChains(target, Eigen::VectorXd::Zero(3), SamplerOptions(), nullptr, nullptr),
               std::invalid_argument);
  SamplerOptions::Metric m;
  EXPECT_TRUE(FromString("dense_e", &m));
  EXPECT_EQ(m, SamplerOptions::kDense);
  EXPECT_FALSE(FromString("euclid", &m));
}

// Density that is -inf everywhere: chains report an error, no crash.
class Nowhere : public LogDensity {
 public:
  int Dimension() const override { return 2; }
  double Evaluate(const Eigen::VectorXd&, Eigen::VectorXd* g) const override {
    if (g) g->setZero(2);
    return -INFINITY;
  }
};

TEST(RunChains, UnusableInitIsAnErrorNotACrash) {
  SamplerOptions o = Small(1, 2, SamplerOptions::kNuts);
  const SampleResult r = RunChains(Nowhere(), Eigen::VectorXd::Zero(2), o, nullptr, nullptr);
  for (const ChainResult& c : r.chains) {
    EXPECT_FALSE(c.error.empty());
    EXPECT_EQ(c.draws.rows(), 0);
  }
}

}  // namespace
}  // namespace ste::mcmc
