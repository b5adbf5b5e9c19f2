// Local polynomial least squares on irregular samples.
#include "ste/trajectory/smoothing.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ste/units.h"

namespace ste::trajectory {

std::vector<LocalFit> LocalPolynomialFit(const std::vector<double>& t_s, const std::vector<double>& y,
                                         const std::vector<double>& t_eval, const LocalFitOptions& opts) {
  if (t_s.size() != y.size())
    throw std::invalid_argument("LocalPolynomialFit: t_s has " + std::to_string(t_s.size()) + " samples, y has " +
                                std::to_string(y.size()));
  if (opts.order < 1 || opts.order > 3)
    throw std::invalid_argument("LocalPolynomialFit: order = " + std::to_string(opts.order) + ", must be 1..3");
  if (!(opts.window_s > 0.0))
    throw std::invalid_argument("LocalPolynomialFit: window_s = " + std::to_string(opts.window_s) + ", must be > 0");
  for (size_t i = 1; i < t_s.size(); ++i)
    if (!(t_s[i] > t_s[i - 1]))
      throw std::invalid_argument("LocalPolynomialFit: t_s not strictly increasing at index " + std::to_string(i));

  // Finite samples only.
  std::vector<double> ts, ys;
  ts.reserve(t_s.size());
  ys.reserve(t_s.size());
  for (size_t i = 0; i < t_s.size(); ++i)
    if (std::isfinite(y[i]) && std::isfinite(t_s[i])) {
      ts.push_back(t_s[i]);
      ys.push_back(y[i]);
    }
  const int p = opts.order + 1;
  const int min_n = opts.min_samples > 0 ? std::max(opts.min_samples, p) : opts.order + 2;
  const double max_half = 0.5 * (opts.max_window_s > 0.0 ? std::max(opts.max_window_s, opts.window_s)
                                                         : 3.0 * opts.window_s);
  const double nan = std::nan("");

  std::vector<LocalFit> out(t_eval.size());
  for (size_t e = 0; e < t_eval.size(); ++e) {
    const double te = t_eval[e];
    LocalFit& f = out[e];
    f.value = f.d1 = f.d2 = nan;
    double half = 0.5 * opts.window_s;
    size_t lo = 0, hi = 0;
    while (true) {
      // Tolerance so that samples exactly on the window edge count despite rounding.
      const double eps = 1e-9 * std::max(1.0, half);
      lo = std::lower_bound(ts.begin(), ts.end(), te - half - eps) - ts.begin();
      hi = std::upper_bound(ts.begin(), ts.end(), te + half + eps) - ts.begin();
      // Samples on both sides of te as well: in a reception gap the nearest
      // min_n samples may all lie on one side, and a polynomial extrapolated
      // from them (stale, quantised values) runs off by hundreds of metres.
      // (Only where the data go on past te: at their ends a fit is one-sided.)
      bool both_sides = true;
      if (!ts.empty()) {
        const auto first = ts.begin() + lo, last = ts.begin() + hi;
        const bool left = !(te > ts.front()) || std::lower_bound(first, last, te) != first;
        const bool right = !(te < ts.back()) || std::upper_bound(first, last, te) != last;
        both_sides = left && right;
      }
      if ((static_cast<int>(hi - lo) >= min_n && both_sides) || half >= max_half) break;
      half = std::min(max_half, half * 1.25);
    }
    const int n = static_cast<int>(hi - lo);
    if (n < min_n) continue;
    // Scaled abscissa u = (t - te) / half keeps the normal equations well conditioned.
    Eigen::MatrixXd a(n, p);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double u = (ts[lo + i] - te) / half;
      double pw = 1.0;
      for (int j = 0; j < p; ++j) {
        a(i, j) = pw;
        pw *= u;
      }
      b(i) = ys[lo + i];
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    if (qr.rank() < p) continue;  // e.g. all samples on one side at a single time
    const Eigen::VectorXd c = qr.solve(b);
    f.n = n;
    f.value = c(0);
    f.d1 = c(1) / half;
    f.d2 = p > 2 ? 2.0 * c(2) / (half * half) : 0.0;
  }
  return out;
}

std::vector<double> LocalPolynomialDerivative(const std::vector<double>& t_s, const std::vector<double>& y,
                                              const std::vector<double>& t_eval, double window_s, int order) {
  LocalFitOptions o;
  o.window_s = window_s;
  o.order = order;
  std::vector<double> d;
  for (const auto& f : LocalPolynomialFit(t_s, y, t_eval, o)) d.push_back(f.d1);
  return d;
}

std::vector<double> LocalPolynomialSmooth(const std::vector<double>& t_s, const std::vector<double>& y,
                                          const std::vector<double>& t_eval, double window_s, int order) {
  LocalFitOptions o;
  o.window_s = window_s;
  o.order = order;
  std::vector<double> v;
  for (const auto& f : LocalPolynomialFit(t_s, y, t_eval, o)) v.push_back(f.value);
  return v;
}

double LocalDerivativeNoise(double sigma, double dt_s, double window_s) {
  // Symmetric window: the even terms are orthogonal to t, so var(c1) = sigma^2 / sum t_k^2.
  const int m = static_cast<int>(std::floor(0.5 * window_s / dt_s + 1e-9));
  double s2 = 0.0;
  for (int k = -m; k <= m; ++k) s2 += (k * dt_s) * (k * dt_s);
  return s2 > 0.0 ? sigma / std::sqrt(s2) : std::nan("");
}

std::vector<double> UnwrapAngles(const std::vector<double>& angle_rad) {
  std::vector<double> out(angle_rad.size(), std::nan(""));
  double offset = 0.0, prev = std::nan("");
  for (size_t i = 0; i < angle_rad.size(); ++i) {
    const double a = angle_rad[i];
    if (!std::isfinite(a)) continue;
    if (std::isfinite(prev)) {
      // Shift by whole turns so the step lies in [-pi, pi]; remainder() does it
      // in one operation (a loop of 2 pi steps never ends for absurd angles).
      const double raw = a - prev;
      offset += std::remainder(raw, 2.0 * units::kPi) - raw;
    }
    out[i] = a + offset;
    prev = a;
  }
  return out;
}

}  // namespace ste::trajectory
