// Local polynomial smoothing and differentiation of irregularly sampled signals
// (a Savitzky-Golay filter generalised to irregular sample times).
//
//   // vs at grid times from altitude samples, quadratic over a 20 s window:
//   std::vector<double> vs_mps = ste::trajectory::LocalPolynomialDerivative(t_s, altitude_m, grid_s, 20.0, 2);
//
// At each evaluation time te the polynomial y ~ c0 + c1 (t - te) + c2 (t - te)^2 + ... is
// fitted by unweighted least squares to the samples with |t - te| <= window_s / 2, so c0 is
// the smoothed value, c1 the first and 2 c2 the second derivative at te.
#pragma once

#include <vector>

namespace ste::trajectory {

struct LocalFit {
  double value = 0.0;  // c0
  double d1 = 0.0;     // first derivative (units of y per second)
  double d2 = 0.0;     // second derivative (0 for order 1)
  int n = 0;           // samples used; 0 = not enough samples (value/d1/d2 are NaN)
};

struct LocalFitOptions {
  double window_s = 20.0;  // full width of the window centred on each evaluation time
  int order = 2;           // polynomial order, 1..3
  // Fewest samples per fit (0 = order + 2, one more than needed to determine the
  // polynomial). Where the window holds fewer, it widens symmetrically up to max_window_s.
  int min_samples = 0;
  double max_window_s = 0.0;  // 0 = 3 * window_s
};

// @param t_s     sample times, strictly increasing (any origin; centred internally)
// @param y       sample values, same size; NaN samples are skipped
// @param t_eval  evaluation times (any order)
// @return one LocalFit per t_eval; n == 0 where even the widest window has too few samples.
// @throw std::invalid_argument  size mismatch, order outside 1..3, window_s <= 0, unsorted t_s.
std::vector<LocalFit> LocalPolynomialFit(const std::vector<double>& t_s, const std::vector<double>& y,
                                         const std::vector<double>& t_eval, const LocalFitOptions& opts);

// First derivative only (NaN where no fit); see LocalPolynomialFit.
std::vector<double> LocalPolynomialDerivative(const std::vector<double>& t_s, const std::vector<double>& y,
                                              const std::vector<double>& t_eval, double window_s, int order = 2);

// Smoothed value only (NaN where no fit).
std::vector<double> LocalPolynomialSmooth(const std::vector<double>& t_s, const std::vector<double>& y,
                                          const std::vector<double>& t_eval, double window_s, int order = 2);

// Standard deviation of the first derivative of a centred least-squares fit of order 2
// or 3 to uniformly spaced samples (spacing dt_s, window_s wide) with white noise sigma:
// sigma / sqrt(sum t_k^2). Used to pick and test windows.
double LocalDerivativeNoise(double sigma, double dt_s, double window_s);

// Unwrap angles [rad] so consecutive finite samples differ by less than pi (NaN kept).
std::vector<double> UnwrapAngles(const std::vector<double>& angle_rad);

}  // namespace ste::trajectory
