// Known targets and helpers for the ste::mcmc tests (not a test source itself).
#pragma once

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Dense>

#include "ste/diagnostics/diagnostics.h"
#include "ste/mcmc/log_density.h"
#include "ste/mcmc/run.h"
#include "ste/mcmc/transforms.h"

namespace ste::mcmc::testing {

// Path of a reference file under data/reference of the source tree.
inline std::string ReferencePath(const std::string& name) {
  return std::string(STE_SOURCE_DIR) + "/data/reference/" + name;
}

// Relative difference with the rules: both NaN -> 0; one NaN -> inf;
// otherwise |a - b| / max(|b|, 1e-300).
inline double RelDiff(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return 0.0;
  if (std::isnan(a) || std::isnan(b)) return INFINITY;
  if (a == b) return 0.0;
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// N(mu, Sigma) with a dense covariance.
class Gaussian : public LogDensity {
 public:
  Gaussian(Eigen::VectorXd mean, const Eigen::MatrixXd& cov) : mean_(std::move(mean)), precision_(cov.inverse()) {}
  int Dimension() const override { return static_cast<int>(mean_.size()); }
  double Evaluate(const Eigen::VectorXd& theta, Eigen::VectorXd* grad) const override {
    const Eigen::VectorXd r = theta - mean_;
    const Eigen::VectorXd pr = precision_ * r;
    if (grad) *grad = -pr;
    return -0.5 * r.dot(pr);
  }

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd precision_;
};

// Independent normals N(0, sd_i^2).
class DiagNormal : public LogDensity {
 public:
  explicit DiagNormal(Eigen::VectorXd sd) : inv_var_(sd.array().square().inverse()) {}
  int Dimension() const override { return static_cast<int>(inv_var_.size()); }
  double Evaluate(const Eigen::VectorXd& theta, Eigen::VectorXd* grad) const override {
    if (grad) *grad = -(theta.array() * inv_var_.array()).matrix();
    return -0.5 * (theta.array().square() * inv_var_.array()).sum();
  }

 private:
  Eigen::VectorXd inv_var_;
};

// Neal's funnel: v ~ N(0, 3^2), x_i | v ~ N(0, exp(v)), i = 1..dim-1; theta = (v, x).
class Funnel : public LogDensity {
 public:
  explicit Funnel(int dim) : dim_(dim) {}
  int Dimension() const override { return dim_; }
  double Evaluate(const Eigen::VectorXd& theta, Eigen::VectorXd* grad) const override {
    const double v = theta[0];
    const int k = dim_ - 1;
    const double ss = theta.tail(k).squaredNorm();
    const double e = std::exp(-v);
    if (grad) {
      grad->resize(dim_);
      (*grad)[0] = -v / 9.0 - 0.5 * k + 0.5 * ss * e;
      grad->tail(k) = -theta.tail(k) * e;
    }
    return -v * v / 18.0 - 0.5 * k * v - 0.5 * ss * e;
  }

 private:
  int dim_;
};

// Banana: x1 ~ N(0, 1), x2 | x1 ~ N(b x1^2, s^2). E[x2] = b, Var[x2] = s^2 + 2 b^2.
class Banana : public LogDensity {
 public:
  Banana(double b, double s) : b_(b), s_(s) {}
  int Dimension() const override { return 2; }
  double Evaluate(const Eigen::VectorXd& t, Eigen::VectorXd* grad) const override {
    const double r = (t[1] - b_ * t[0] * t[0]) / s_;
    if (grad) {
      grad->resize(2);
      (*grad)[0] = -t[0] + r / s_ * 2.0 * b_ * t[0];
      (*grad)[1] = -r / s_;
    }
    return -0.5 * t[0] * t[0] - 0.5 * r * r;
  }

 private:
  double b_, s_;
};

// x ~ half-normal of scale s (density proportional to exp(-x^2 / (2 s^2)) on
// x > 0), sampled in u through a lower-bound transform x = t(u): a posterior
// piled against a bound, as C_D0 against 0 on a real climb. E x = s sqrt(2 / pi),
// E x^2 = s^2.
class HalfNormalThrough : public LogDensity {
 public:
  HalfNormalThrough(double s, Bijection t) : s_(s), t_(t) {}
  int Dimension() const override { return 1; }
  double Evaluate(const Eigen::VectorXd& u, Eigen::VectorXd* grad) const override {
    const double x = t_.Value(u[0]);
    if (grad) {
      grad->resize(1);
      (*grad)[0] = -x / (s_ * s_) * t_.DxDu(u[0]) + t_.DLogJacobianDu(u[0]);
    }
    return -0.5 * x * x / (s_ * s_) + t_.LogJacobian(u[0]);
  }

 private:
  double s_;
  Bijection t_;
};

// Pooled draws of a function of the draws as draws x chains.
template <typename F>
Eigen::MatrixXd Derived(const SampleResult& r, F f) {
  const Eigen::Index n = r.chains[0].draws.rows();
  Eigen::MatrixXd out(n, static_cast<Eigen::Index>(r.chains.size()));
  for (size_t c = 0; c < r.chains.size(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) out(i, c) = f(r.chains[c].draws.row(i));
  }
  return out;
}

// |mean(x) - truth| in units of its MCSE.
inline double ZScore(const Eigen::MatrixXd& x, double truth) {
  return std::abs(x.mean() - truth) / ste::diagnostics::McseMean(x);
}

}  // namespace ste::mcmc::testing
