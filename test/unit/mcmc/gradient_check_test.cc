// CheckGradient passes correct gradients and names the wrong coordinate otherwise.
#include "ste/mcmc/gradient_check.h"

#include <gtest/gtest.h>

#include "mcmc_test_targets.h"

namespace ste::mcmc {
namespace {

// Banana with a deliberate error in d/dx2 when `broken`.
class MaybeBroken : public LogDensity {
 public:
  explicit MaybeBroken(bool broken) : broken_(broken), banana_(1.0, 0.5) {}
  int Dimension() const override { return 2; }
  double Evaluate(const Eigen::VectorXd& t, Eigen::VectorXd* g) const override {
    const double lp = banana_.Evaluate(t, g);
    if (g && broken_) (*g)[1] *= 1.001;
    return lp;
  }
  std::vector<std::string> ParameterNames() const override { return {"x1", "x2"}; }

 private:
  bool broken_;
  testing::Banana banana_;
};

TEST(CheckGradient, AcceptsCorrectGradients) {
  Eigen::VectorXd t(2);
  t << 0.7, -1.3;
  const GradientCheckResult r = CheckGradient(MaybeBroken(false), t, 1e-7);
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_LT(r.max_error, 1e-7);
  testing::Funnel funnel(10);
  Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(10, -1.0, 2.0);
  EXPECT_TRUE(CheckGradient(funnel, f, 1e-7).ok);
  Eigen::MatrixXd cov(3, 3);
  cov << 2, 0.5, 0.1, 0.5, 1, 0.2, 0.1, 0.2, 0.5;
  testing::Gaussian g(Eigen::VectorXd::Ones(3), cov);
  EXPECT_TRUE(CheckGradient(g, Eigen::VectorXd::Constant(3, 50.0), 1e-7).ok);
}

TEST(CheckGradient, FindsAWrongCoordinate) {
  Eigen::VectorXd t(2);
  t << 0.7, -1.3;
  const GradientCheckResult r = CheckGradient(MaybeBroken(true), t, 1e-6);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.worst_index, 1);
  EXPECT_GT(r.max_error, 1e-4);
  EXPECT_NE(r.message.find("x2"), std::string::npos) << r.message;
}

TEST(CheckGradient, NonFiniteAndMisuse) {
  testing::Funnel funnel(3);
  Eigen::VectorXd t(3);
  t << -800.0, 1.0, 1.0;  // exp(800) overflows
  EXPECT_FALSE(CheckGradient(funnel, t, 1e-6).ok);
  EXPECT_THROW(CheckGradient(funnel, Eigen::VectorXd::Zero(2), 1e-6), std::invalid_argument);
  EXPECT_THROW(CheckGradient(funnel, Eigen::VectorXd::Zero(3), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace ste::mcmc
