// Finite-difference gradient check; see include/ste/mcmc/gradient_check.h.
#include "ste/mcmc/gradient_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ste::mcmc {

GradientCheckResult CheckGradient(const LogDensity& density, const Eigen::VectorXd& theta, double rel_tol,
                                  double step) {
  const int n = density.Dimension();
  if (theta.size() != n) {
    throw std::invalid_argument("CheckGradient: theta has size " + std::to_string(theta.size()) +
                                ", density.Dimension() = " + std::to_string(n));
  }
  if (!(rel_tol > 0.0) || !(step > 0.0)) {
    throw std::invalid_argument("CheckGradient: rel_tol and step must be > 0");
  }
  GradientCheckResult r;
  r.analytic.setZero(n);
  r.numeric.setZero(n);
  r.log_density = density.Evaluate(theta, &r.analytic);
  if (!std::isfinite(r.log_density) || !r.analytic.allFinite()) {
    r.message = "CheckGradient: log density or gradient not finite at theta";
    return r;
  }
  const std::vector<std::string> names = density.ParameterNames();
  Eigen::VectorXd t = theta;
  for (int i = 0; i < n; ++i) {
    const double h = step * std::max(1.0, std::abs(theta[i]));
    t[i] = theta[i] + h;
    const double f_plus = density.Evaluate(t, nullptr);
    t[i] = theta[i] - h;
    const double f_minus = density.Evaluate(t, nullptr);
    t[i] = theta[i];
    r.numeric[i] = (f_plus - f_minus) / (2.0 * h);
    const double err = std::abs(r.analytic[i] - r.numeric[i]) /
                       std::max({1.0, std::abs(r.analytic[i]), std::abs(r.numeric[i])});
    if (!std::isfinite(err)) {
      r.max_error = INFINITY;
      r.worst_index = i;
      break;
    }
    if (err > r.max_error || r.worst_index < 0) {
      r.max_error = err;
      r.worst_index = i;
    }
  }
  r.ok = r.max_error <= rel_tol;
  if (!r.ok && r.worst_index >= 0) {
    const int i = r.worst_index;
    const std::string name = i < static_cast<int>(names.size()) ? names[i] : std::to_string(i);
    r.message = "CheckGradient: d/d " + name + ": analytic " + std::to_string(r.analytic[i]) + ", numeric " +
                std::to_string(r.numeric[i]) + ", error " + std::to_string(r.max_error) + " > " +
                std::to_string(rel_tol);
  }
  return r;
}

}  // namespace ste::mcmc
