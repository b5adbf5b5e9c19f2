// Bijections between constrained parameters x and unconstrained u in R,
// with log|dx/du| for the change of variables, written once for double and
// for ceres::Jet (call with any scalar T that has exp/log/log1p/abs).
//
//   identity     x = u                               log J = 0
//   lower bound  x = lo + exp(u)                     log J = u
//   softplus     x = lo + c * log(1 + exp(u))        log J = log c + log logistic(u)
//   interval     x = lo + (hi - lo) * logistic(u)    log J = log(hi - lo) - |u| - 2 log1p(exp(-|u|))
//   probit       x = lo + (hi - lo) * Phi(u)         log J = log(hi - lo) - u^2/2 - log(2 pi)/2
//
// The probit interval is for a parameter whose prior is uniform on (lo, hi):
// the uniform prior times this Jacobian is exactly N(0, 1) in u, so a
// prior-dominated posterior is Gaussian in the sampler's coordinate (under the
// logistic it is a logistic density, whose flat tails and peaked centre no
// fixed metric matches). x saturates to hi for u > ~8.3 and to lo for u < ~-38.
//
// The softplus lower bound is for a parameter whose posterior may pile against
// its bound (C_D0 against 0): below c it is the exponential map, above c it is
// linear, so a posterior with mass near the bound has an exponential tail
// towards it and a Gaussian one away from it. Under exp the far side becomes
// the log of a half-normal, whose curvature grows as x^2 / sd^2 and forces the
// integrator's step down (divergences). c is the scale that separates the two.
//
// For each: Value(u), Inverse(x), LogJacobian(u), DxDu(u), DLogJacobianDu(u) so a
// hand-written gradient can apply the chain rule:
//   d/du [log p(x(u)) + log J(u)] = (d log p / dx) * DxDu(u) + DLogJacobianDu(u).
// The interval form never evaluates exp of a positive number, so it is finite
// for all finite u (x saturates to lo or hi only when |u| > ~37).
//
// Example:
//   using namespace ste::mcmc;
//   const Bijection e_tf = Bijection::Interval(0.5, 1.2);
//   double u = e_tf.Inverse(0.85);
//   double x = e_tf.Value(u);                 // 0.85
//   double lp = log_prior(x) + e_tf.LogJacobian(u);
#pragma once

#include <cmath>
#include <limits>

#include "ste/diagnostics/diagnostics.h"

namespace ste::mcmc {

// Numerically stable logistic 1 / (1 + exp(-u)). Kink at u = 0 (branch only, smooth).
template <typename T>
T Logistic(const T& u) {
  using std::exp;
  if (u >= T(0.0)) return T(1.0) / (T(1.0) + exp(-u));
  const T e = exp(u);
  return e / (T(1.0) + e);
}

// log(logistic(u)) = -log1p(exp(-u)), stable for both signs.
template <typename T>
T LogLogistic(const T& u) {
  using std::exp;
  using std::log1p;
  if (u >= T(0.0)) return -log1p(exp(-u));
  return u - log1p(exp(u));
}

struct IdentityTransform {
  template <typename T> T Value(const T& u) const { return u; }
  double Inverse(double x) const { return x; }
  template <typename T> T LogJacobian(const T& /*u*/) const { return T(0.0); }
  template <typename T> T DxDu(const T& /*u*/) const { return T(1.0); }
  template <typename T> T DLogJacobianDu(const T& /*u*/) const { return T(0.0); }
};

// x = lo + exp(u), x in (lo, inf).
struct LowerBoundTransform {
  double lo = 0.0;
  template <typename T> T Value(const T& u) const { using std::exp; return T(lo) + exp(u); }
  // Precondition x > lo; returns -inf at x == lo, NaN below.
  double Inverse(double x) const { return std::log(x - lo); }
  template <typename T> T LogJacobian(const T& u) const { return u; }
  template <typename T> T DxDu(const T& u) const { using std::exp; return exp(u); }
  template <typename T> T DLogJacobianDu(const T& /*u*/) const { return T(1.0); }
};

// x = lo + c * softplus(u), x in (lo, inf); precondition c > 0.
struct SoftplusLowerBoundTransform {
  double lo = 0.0;
  double c = 1.0;
  // log(1 + exp(u)) without overflow for large u or loss of precision for negative u.
  template <typename T> static T Softplus(const T& u) {
    using std::exp;
    using std::log1p;
    if (u > T(0.0)) return u + log1p(exp(-u));
    return log1p(exp(u));
  }
  template <typename T> T Value(const T& u) const { return T(lo) + T(c) * Softplus(u); }
  // Precondition x > lo: u = log(expm1(y)), y = (x - lo) / c; -inf at x == lo.
  double Inverse(double x) const {
    const double y = (x - lo) / c;
    return y > 1.0 ? y + std::log(-std::expm1(-y)) : std::log(std::expm1(y));
  }
  template <typename T> T LogJacobian(const T& u) const { return T(std::log(c)) + LogLogistic(u); }
  template <typename T> T DxDu(const T& u) const { return T(c) * Logistic(u); }
  template <typename T> T DLogJacobianDu(const T& u) const { return Logistic(T(-u)); }
};

// x = lo + (hi - lo) * logistic(u), x in (lo, hi); precondition hi > lo.
struct IntervalTransform {
  double lo = 0.0;
  double hi = 1.0;
  template <typename T> T Value(const T& u) const { return T(lo) + T(hi - lo) * Logistic(u); }
  // Precondition lo < x < hi; logit of the scaled value, stable near both ends.
  double Inverse(double x) const {
    const double width = hi - lo;
    return std::log((x - lo) / width) - std::log1p(-(x - lo) / width);
  }
  template <typename T> T LogJacobian(const T& u) const {
    using std::log;
    return T(log(hi - lo)) + LogLogistic(u) + LogLogistic(T(-u));
  }
  template <typename T> T DxDu(const T& u) const {
    return T(hi - lo) * Logistic(u) * Logistic(T(-u));
  }
  template <typename T> T DLogJacobianDu(const T& u) const {
    return T(1.0) - T(2.0) * Logistic(u);
  }
};

// x = lo + (hi - lo) * Phi(u), Phi the standard normal CDF; precondition hi > lo.
struct ProbitIntervalTransform {
  double lo = 0.0;
  double hi = 1.0;
  template <typename T> T Value(const T& u) const {
    using std::erfc;
    // Each side from its own tail, so x keeps its precision near lo and near hi.
    if (u < T(0.0)) return T(lo) + T(hi - lo) * T(0.5) * erfc(-u * T(M_SQRT1_2));
    return T(hi) - T(hi - lo) * T(0.5) * erfc(u * T(M_SQRT1_2));
  }
  // Precondition lo < x < hi.
  double Inverse(double x) const { return diagnostics::InverseNormalCdf((x - lo) / (hi - lo)); }
  template <typename T> T LogJacobian(const T& u) const {
    return T(std::log(hi - lo) - 0.5 * std::log(2.0 * M_PI)) - T(0.5) * u * u;
  }
  template <typename T> T DxDu(const T& u) const {
    using std::exp;
    return T((hi - lo) / std::sqrt(2.0 * M_PI)) * exp(T(-0.5) * u * u);
  }
  template <typename T> T DLogJacobianDu(const T& u) const { return -u; }
};

// Run-time choice of one of the transforms (e.g. from a prior table).
struct Bijection {
  enum class Kind { kIdentity, kLowerBound, kSoftplusLowerBound, kInterval, kProbitInterval };
  Kind kind = Kind::kIdentity;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  double scale = 1.0;  // c of the softplus lower bound

  static Bijection Identity() { return {}; }
  static Bijection LowerBound(double lo) { return {Kind::kLowerBound, lo, std::numeric_limits<double>::infinity()}; }
  static Bijection SoftplusLowerBound(double lo, double scale) {
    return {Kind::kSoftplusLowerBound, lo, std::numeric_limits<double>::infinity(), scale};
  }
  bool lower_bounded_only() const { return kind == Kind::kLowerBound || kind == Kind::kSoftplusLowerBound; }
  static Bijection Interval(double lo, double hi) { return {Kind::kInterval, lo, hi}; }
  static Bijection ProbitInterval(double lo, double hi) { return {Kind::kProbitInterval, lo, hi}; }
  bool bounded() const { return kind == Kind::kInterval || kind == Kind::kProbitInterval; }

  // -d^2/du^2 log J(u): the transform's contribution to the curvature of the
  // negative log density (used by Gauss-Newton Hessians in u).
  double NegLogJacobianCurvature(double u) const {
    switch (kind) {
      case Kind::kInterval: {
        const double s = Logistic(u);
        return 2.0 * s * (1.0 - s);
      }
      case Kind::kProbitInterval: return 1.0;
      case Kind::kSoftplusLowerBound: {
        const double s = Logistic(u);
        return s * (1.0 - s);
      }
      default: return 0.0;
    }
  }

  template <typename T> T Value(const T& u) const {
    switch (kind) {
      case Kind::kLowerBound: return LowerBoundTransform{lo}.Value(u);
      case Kind::kSoftplusLowerBound: return SoftplusLowerBoundTransform{lo, scale}.Value(u);
      case Kind::kInterval: return IntervalTransform{lo, hi}.Value(u);
      case Kind::kProbitInterval: return ProbitIntervalTransform{lo, hi}.Value(u);
      default: return u;
    }
  }
  double Inverse(double x) const {
    switch (kind) {
      case Kind::kLowerBound: return LowerBoundTransform{lo}.Inverse(x);
      case Kind::kSoftplusLowerBound: return SoftplusLowerBoundTransform{lo, scale}.Inverse(x);
      case Kind::kInterval: return IntervalTransform{lo, hi}.Inverse(x);
      case Kind::kProbitInterval: return ProbitIntervalTransform{lo, hi}.Inverse(x);
      default: return x;
    }
  }
  template <typename T> T LogJacobian(const T& u) const {
    switch (kind) {
      case Kind::kLowerBound: return LowerBoundTransform{lo}.LogJacobian(u);
      case Kind::kSoftplusLowerBound: return SoftplusLowerBoundTransform{lo, scale}.LogJacobian(u);
      case Kind::kInterval: return IntervalTransform{lo, hi}.LogJacobian(u);
      case Kind::kProbitInterval: return ProbitIntervalTransform{lo, hi}.LogJacobian(u);
      default: return T(0.0);
    }
  }
  template <typename T> T DxDu(const T& u) const {
    switch (kind) {
      case Kind::kLowerBound: return LowerBoundTransform{lo}.DxDu(u);
      case Kind::kSoftplusLowerBound: return SoftplusLowerBoundTransform{lo, scale}.DxDu(u);
      case Kind::kInterval: return IntervalTransform{lo, hi}.DxDu(u);
      case Kind::kProbitInterval: return ProbitIntervalTransform{lo, hi}.DxDu(u);
      default: return T(1.0);
    }
  }
  template <typename T> T DLogJacobianDu(const T& u) const {
    switch (kind) {
      case Kind::kLowerBound: return T(1.0);
      case Kind::kSoftplusLowerBound: return SoftplusLowerBoundTransform{lo, scale}.DLogJacobianDu(u);
      case Kind::kInterval: return IntervalTransform{lo, hi}.DLogJacobianDu(u);
      case Kind::kProbitInterval: return ProbitIntervalTransform{lo, hi}.DLogJacobianDu(u);
      default: return T(0.0);
    }
  }
};

}  // namespace ste::mcmc
