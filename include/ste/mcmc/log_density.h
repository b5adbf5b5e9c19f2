// Log density interface seen by every sampler in ste::mcmc.
//
// A LogDensity maps an UNCONSTRAINED parameter vector theta (R^n) to
// log p(theta | data) + const, including the log|Jacobian| of any transform
// from constrained parameters (see transforms.h). Samplers never see the
// aircraft model; they only call Evaluate().
//
// Contract:
//  - Evaluate() returns -inf where the density cannot be evaluated (outside
//    the support, physics failure, non-finite intermediate); it never throws
//    because of the value of theta.
//  - If `grad` is non-null it is resized to Dimension() and filled with
//    d log p / d theta (only meaningful when the return value is finite).
//  - Evaluate() is const and must be safe to call concurrently from several
//    threads (one per chain): no mutable caches without synchronisation.
//
// Example:
//   class StdNormal : public ste::mcmc::LogDensity {
//    public:
//     int Dimension() const override { return 3; }
//     double Evaluate(const Eigen::VectorXd& t, Eigen::VectorXd* g) const override {
//       if (g) *g = -t;
//       return -0.5 * t.squaredNorm();
//     }
//   };
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace ste::mcmc {

class LogDensity {
 public:
  virtual ~LogDensity() = default;

  // Number of unconstrained parameters n (> 0).
  virtual int Dimension() const = 0;

  // @param theta unconstrained point, size Dimension().
  // @param grad  if non-null, receives the gradient (size Dimension()).
  // @return log density up to a constant, or -inf if it cannot be evaluated.
  virtual double Evaluate(const Eigen::VectorXd& theta, Eigen::VectorXd* grad) const = 0;

  // Names of the unconstrained parameters, Stan style ("cd0", "m.1", ...).
  // Default: "theta.1" ... "theta.n".
  virtual std::vector<std::string> ParameterNames() const {
    std::vector<std::string> names;
    const int n = Dimension();
    names.reserve(n);
    for (int i = 0; i < n; ++i) names.push_back("theta." + std::to_string(i + 1));
    return names;
  }
};

}  // namespace ste::mcmc
