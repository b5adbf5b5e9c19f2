// The floor of the NUTS cost per draw: step size and leapfrogs per draw that
// this sampler (diagonal metric, Stan's windowed adaptation, target acceptance
// 0.8) reaches on a d-dimensional standard normal, the best case for a
// perfectly whitened posterior of that dimension. Compared with the same
// numbers on the STE model (summary.json diagnostics) it says how much of the
// sampling cost is geometry and how much is dimension.
//
//   build-bench/bench/nuts_floor_bench [d ...]      # default 100 611 2130
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ste/mcmc/run.h"

namespace {

class StandardNormal : public ste::mcmc::LogDensity {
 public:
  explicit StandardNormal(int d) : d_(d) {}
  int Dimension() const override { return d_; }
  double Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* grad) const override {
    if (grad) *grad = -x;
    return -0.5 * x.squaredNorm();
  }

 private:
  int d_;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> dims;
  for (int i = 1; i < argc; ++i) dims.push_back(std::atoi(argv[i]));
  if (dims.empty()) dims = {100, 611, 2130};
  std::printf("| dimension | chains x (warm-up + draws) | step size | leapfrogs per draw |\n|---|---|---|---|\n");
  for (int d : dims) {
    if (d < 1) {
      std::fprintf(stderr, "nuts_floor_bench: dimension must be >= 1, got %d\n", d);
      return 64;
    }
    StandardNormal target(d);
    ste::mcmc::SamplerOptions o;
    o.chains = 4;
    o.warmup = 500;
    o.draws = 1000;
    o.seed = 1;
    o.integrator = ste::mcmc::SamplerOptions::kLeapfrog;
    const ste::mcmc::SampleResult r = ste::mcmc::RunChains(target, Eigen::VectorXd::Zero(d), o, nullptr, nullptr);
    int col = -1;
    for (size_t i = 0; i < r.stat_names.size(); ++i)
      if (r.stat_names[i] == "n_leapfrog__") col = static_cast<int>(i);
    double step = 0, leapfrogs = 0;
    for (const auto& c : r.chains) {
      step += c.adaptation.step_size / r.chains.size();
      if (col >= 0) leapfrogs += c.stats.col(col).mean() / r.chains.size();
    }
    std::printf("| %d | %d x (%d + %d) | %.3f | %.1f |\n", d, o.chains, o.warmup, o.draws, step, leapfrogs);
  }
  return 0;
}
