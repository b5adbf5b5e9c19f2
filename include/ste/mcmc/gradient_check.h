// Central finite-difference check of a LogDensity's analytic gradient.
//
// For each coordinate i, numeric_i = (f(theta + h e_i) - f(theta - h e_i)) / (2h)
// with h = step * max(1, |theta_i|) (default step 6e-6 ~ cbrt(machine eps)), and
// error_i = |analytic_i - numeric_i| / max(1, |analytic_i|, |numeric_i|), i.e. a
// relative error that becomes absolute for gradients below 1 in magnitude.
//
// Example:
//   auto r = ste::mcmc::CheckGradient(density, theta, 1e-6);
//   EXPECT_TRUE(r.ok) << r.message;
#pragma once

#include <string>

#include <Eigen/Core>

#include "ste/mcmc/log_density.h"

namespace ste::mcmc {

struct GradientCheckResult {
  bool ok = false;
  double max_error = 0.0;    // max_i error_i (see above)
  int worst_index = -1;
  double log_density = 0.0;  // at theta
  Eigen::VectorXd analytic;
  Eigen::VectorXd numeric;
  std::string message;       // names the worst coordinate when !ok
};

// @param rel_tol tolerance on max_error (> 0).
// @param step    relative finite-difference step (> 0).
// @return ok = false also when f or a gradient entry at theta (or at a
//         displaced point) is not finite.
// @throw std::invalid_argument if theta has the wrong size or rel_tol/step <= 0.
GradientCheckResult CheckGradient(const LogDensity& density, const Eigen::VectorXd& theta, double rel_tol,
                                  double step = 6e-6);

}  // namespace ste::mcmc
