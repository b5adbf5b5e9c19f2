// A term may have any number of parameter blocks: a 20-block term (more than
// any model term today) evaluates, and its cost and gradient are the ones
// derived by hand.
#include "ste/model/program.h"

#include <ceres/dynamic_autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <vector>

namespace ste::model {
namespace {

// r = sum_i w_i x_i over n one-element blocks.
struct WeightedSum {
  std::vector<double> w;
  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    r[0] = T(0.0);
    for (size_t i = 0; i < w.size(); ++i) r[0] += T(w[i]) * p[i][0];
    return true;
  }
};

TEST(ModelProgram, ATermWithManyBlocks) {
  constexpr int n = 20;
  ModelProgram prog;
  std::vector<int> blocks;
  std::vector<double> w;
  for (int i = 0; i < n; ++i) {
    blocks.push_back(prog.AddBlock("b." + std::to_string(i + 1), {0.1 * (i + 1)}));
    w.push_back(1.0 + 0.5 * i);
  }
  auto* cost = new ceres::DynamicAutoDiffCostFunction<WeightedSum, 4>(new WeightedSum{w});
  for (int i = 0; i < n; ++i) cost->AddParameterBlock(1);
  cost->SetNumResiduals(1);
  prog.AddTerm(cost, blocks, ResidualTerm::kObservation);
  EXPECT_EQ(prog.max_blocks_per_term(), n);
  const std::vector<double>& x = prog.initial();
  double r = 0;
  for (int i = 0; i < n; ++i) r += w[i] * x[i];
  double res = 0, c = 0;
  ASSERT_TRUE(prog.TermResiduals(0, x.data(), &res));
  EXPECT_NEAR(res, r, 1e-12);
  ASSERT_TRUE(prog.Cost(x.data(), &c));
  EXPECT_NEAR(c, 0.5 * r * r, 1e-12);
  std::vector<double> g(n);
  ASSERT_TRUE(prog.CostAndGradient(x.data(), &c, g.data()));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(g[i], r * w[i], 1e-12) << i;  // d(r^2 / 2)/dx_i = r w_i
}

}  // namespace
}  // namespace ste::model
