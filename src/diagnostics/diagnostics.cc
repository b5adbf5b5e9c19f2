// MCMC diagnostics after ArviZ 0.23 / Vehtari et al. 2021; see include/ste/diagnostics/diagnostics.h.
#include "ste/diagnostics/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace ste::diagnostics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kResolution = 1e-15;  // numpy finfo(float).resolution

bool Invalid(const Eigen::MatrixXd& x) {
  if (x.rows() < 4 || x.cols() < 1 || !x.allFinite()) return true;
  return x.maxCoeff() - x.minCoeff() < kResolution;
}

// Split each chain in two halves (the middle draw is dropped for odd lengths):
// columns are first halves of all chains, then second halves (ArviZ order).
Eigen::MatrixXd SplitChains(const Eigen::MatrixXd& x) {
  const Eigen::Index n = x.rows(), m = x.cols(), half = n / 2;
  Eigen::MatrixXd out(half, 2 * m);
  out.leftCols(m) = x.topRows(half);
  out.rightCols(m) = x.bottomRows(half);
  return out;
}

// Fractional ranks (1-based, average for ties) over all entries.
Eigen::MatrixXd Ranks(const Eigen::MatrixXd& x) {
  const Eigen::Index size = x.size();
  std::vector<Eigen::Index> idx(size);
  std::iota(idx.begin(), idx.end(), 0);
  const double* v = x.data();
  std::stable_sort(idx.begin(), idx.end(), [v](Eigen::Index a, Eigen::Index b) { return v[a] < v[b]; });
  Eigen::MatrixXd r(x.rows(), x.cols());
  double* rd = r.data();
  for (Eigen::Index i = 0; i < size;) {
    Eigen::Index j = i;
    while (j + 1 < size && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double avg = 0.5 * (static_cast<double>(i + 1) + static_cast<double>(j + 1));
    for (Eigen::Index k = i; k <= j; ++k) rd[idx[k]] = avg;
    i = j + 1;
  }
  return r;
}

Eigen::MatrixXd ZScale(const Eigen::MatrixXd& x) {
  Eigen::MatrixXd z = Ranks(x);
  const double n = static_cast<double>(x.size());
  constexpr double c = 3.0 / 8.0;
  for (Eigen::Index i = 0; i < z.size(); ++i) z.data()[i] = InverseNormalCdf((z.data()[i] - c) / (n - 2 * c + 1));
  return z;
}

double VarDdof1(const Eigen::VectorXd& v) {
  const double mean = v.mean();
  return (v.array() - mean).square().sum() / (v.size() - 1.0);
}

// Classic R-hat of (already split) chains, ArviZ `_rhat`.
double RhatBasic(const Eigen::MatrixXd& x) {
  if (!x.allFinite() || x.cols() < 2 || x.rows() < 2) return kNaN;
  const double n = static_cast<double>(x.rows());
  const Eigen::VectorXd chain_mean = x.colwise().mean().transpose();
  Eigen::VectorXd chain_var(x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) chain_var[c] = VarDdof1(x.col(c));
  const double between = n * VarDdof1(chain_mean);
  const double within = chain_var.mean();
  return std::sqrt((between / within + n - 1.0) / n);
}

// ArviZ `_ess` on chains given as columns (autocovariances computed lazily,
// biased estimator / n as the FFT version).
double EssRaw(const Eigen::MatrixXd& x) {
  if (!x.allFinite()) return kNaN;
  const Eigen::Index n_draw = x.rows(), n_chain = x.cols();
  if (x.maxCoeff() - x.minCoeff() < kResolution) return static_cast<double>(x.size());
  if (n_draw < 4) return kNaN;
  const Eigen::RowVectorXd chain_mean = x.colwise().mean();
  const Eigen::MatrixXd centred = x.rowwise() - chain_mean;
  const double nd = static_cast<double>(n_draw);
  // Mean over chains of the lag-t autocovariance.
  auto mean_acov = [&](Eigen::Index t) {
    double s = 0.0;
    for (Eigen::Index c = 0; c < n_chain; ++c) {
      s += centred.col(c).head(n_draw - t).dot(centred.col(c).tail(n_draw - t)) / nd;
    }
    return s / static_cast<double>(n_chain);
  };
  const double mean_var = mean_acov(0) * nd / (nd - 1.0);
  double var_plus = mean_var * (nd - 1.0) / nd;
  if (n_chain > 1) var_plus += VarDdof1(chain_mean.transpose());

  std::vector<double> rho(n_draw, 0.0);
  double rho_even = 1.0;
  rho[0] = rho_even;
  double rho_odd = 1.0 - (mean_var - mean_acov(1)) / var_plus;
  rho[1] = rho_odd;

  // Geyer's initial positive sequence.
  Eigen::Index t = 1;
  while (t < n_draw - 3 && (rho_even + rho_odd) > 0.0) {
    rho_even = 1.0 - (mean_var - mean_acov(t + 1)) / var_plus;
    rho_odd = 1.0 - (mean_var - mean_acov(t + 2)) / var_plus;
    if ((rho_even + rho_odd) >= 0.0) {
      rho[t + 1] = rho_even;
      rho[t + 2] = rho_odd;
    }
    t += 2;
  }
  const Eigen::Index max_t = t - 2;
  if (rho_even > 0.0) rho[max_t + 1] = rho_even;

  // Geyer's initial monotone sequence.
  t = 1;
  while (t <= max_t - 2) {
    if ((rho[t + 1] + rho[t + 2]) > (rho[t - 1] + rho[t])) {
      rho[t + 1] = (rho[t - 1] + rho[t]) / 2.0;
      rho[t + 2] = rho[t + 1];
    }
    t += 2;
  }
  const double ess = static_cast<double>(n_chain) * nd;
  double sum = 0.0;
  for (Eigen::Index k = 0; k <= max_t; ++k) sum += rho[k];
  double tau_hat = -1.0 + 2.0 * sum + ((max_t + 1 < n_draw) ? rho[max_t + 1] : 0.0);
  tau_hat = std::max(tau_hat, 1.0 / std::log10(ess));
  return ess / tau_hat;
}

double QuantileSorted(const std::vector<double>& sorted, double prob) {
  const double pos = prob * (static_cast<double>(sorted.size()) - 1.0);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

}  // namespace

namespace {

// Regularised upper incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a), x > 0:
// the power series of P = 1 - Q below x = a + 1, the continued fraction of Q
// (modified Lentz) above, both to double precision.
double UpperRegularisedGamma(double a, double x) {
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000 && std::fabs(term) > 1e-17 * std::fabs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return 1.0 - sum * std::exp(log_prefactor);
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, f = d;
  for (int n = 1; n < 1000; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    f *= delta;
    if (std::fabs(delta - 1.0) < 1e-16) break;
  }
  return std::exp(log_prefactor) * f;
}

}  // namespace

double ChiSquareQuantile(double p, int k) {
  if (!(p > 0.0 && p < 1.0) || k < 0) return kNaN;
  if (k == 0) return 0.0;
  if (k == 1) {
    const double z = InverseNormalCdf(0.5 * (1.0 + p));
    return z * z;
  }
  if (k == 2) return -2.0 * std::log1p(-p);
  // Wilson-Hilferty start, then Newton on Q(k/2, x/2) = 1 - p (in the upper
  // tail, where the quantiles of interest lie, Q keeps its relative accuracy).
  const double a = 0.5 * k, c = 2.0 / (9.0 * k);
  const double w = 1.0 - c + InverseNormalCdf(p) * std::sqrt(c);
  double x = std::max(k * w * w * w, 1e-3);
  for (int it = 0; it < 50; ++it) {
    const double log_pdf = (a - 1.0) * std::log(0.5 * x) - 0.5 * x - std::lgamma(a) - std::log(2.0);
    const double step = (UpperRegularisedGamma(a, 0.5 * x) - (1.0 - p)) / std::exp(log_pdf);  // dQ/dx = -pdf
    x = std::max(x + step, 0.5 * x);
    if (std::fabs(step) < 1e-12 * x) break;
  }
  return x;
}

double InverseNormalCdf(double p) {
  if (std::isnan(p) || p < 0.0 || p > 1.0) return kNaN;
  if (p == 0.0) return -std::numeric_limits<double>::infinity();
  if (p == 1.0) return std::numeric_limits<double>::infinity();
  // Acklam (2003) rational approximation, relative error < 1.2e-9.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - kLow) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // One Halley step on Phi(x) - p (Phi via erfc, accurate in both tails).
  constexpr double kSqrt2 = 1.41421356237309504880;
  constexpr double kSqrt2Pi = 2.50662827463100050242;
  double e;
  if (x < 0.0) {
    e = 0.5 * std::erfc(-x / kSqrt2) - p;
  } else {
    e = (1.0 - p) - 0.5 * std::erfc(x / kSqrt2);  // = Phi(x) - p computed from the upper tail
  }
  const double u = e * kSqrt2Pi * std::exp(0.5 * x * x);
  x = x - u / (1.0 + 0.5 * x * u);
  return x;
}

double SplitRhat(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  return RhatBasic(SplitChains(draws));
}

double RankNormalizedSplitRhat(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  return RhatBasic(ZScale(SplitChains(draws)));
}

double FoldedSplitRhat(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  Eigen::MatrixXd split = SplitChains(draws);
  std::vector<double> v(split.data(), split.data() + split.size());
  std::sort(v.begin(), v.end());
  const double median = QuantileSorted(v, 0.5);
  split = (split.array() - median).abs().matrix();
  return RhatBasic(ZScale(split));
}

double RankRhat(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  return std::max(RankNormalizedSplitRhat(draws), FoldedSplitRhat(draws));
}

double EssBulk(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  return EssRaw(ZScale(SplitChains(draws)));
}

double EssMean(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  return EssRaw(SplitChains(draws));
}

double EssQuantile(const Eigen::MatrixXd& draws, double prob) {
  if (Invalid(draws) || !(prob >= 0.0 && prob <= 1.0)) return kNaN;
  const double q = Quantile(draws, prob);
  const Eigen::MatrixXd indicator = (draws.array() <= q).cast<double>().matrix();
  return EssRaw(SplitChains(indicator));
}

double EssTail(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  return std::min(EssQuantile(draws, 0.05), EssQuantile(draws, 0.95));
}

double McseMean(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  const double mean = draws.mean();
  const double sd = std::sqrt((draws.array() - mean).square().sum() / (draws.size() - 1.0));
  return sd / std::sqrt(EssMean(draws));
}

double McseSd(const Eigen::MatrixXd& draws) {
  if (Invalid(draws)) return kNaN;
  // Delta method on the variance with the ESS of the squared deviations.
  const Eigen::MatrixXd sq = (draws.array() - draws.mean()).square().matrix();
  const double ess = EssRaw(SplitChains(sq));
  const double evar = sq.mean();
  const double varvar = (sq.array().square().mean() - evar * evar) / ess;
  const double varsd = varvar / evar / 4.0;
  return std::sqrt(varsd);
}

double Quantile(const Eigen::MatrixXd& draws, double prob) {
  if (draws.size() == 0 || !draws.allFinite() || !(prob >= 0.0 && prob <= 1.0)) return kNaN;
  std::vector<double> v(draws.data(), draws.data() + draws.size());
  std::sort(v.begin(), v.end());
  return QuantileSorted(v, prob);
}

Eigen::VectorXd Ebfmi(const Eigen::MatrixXd& energy) {
  Eigen::VectorXd out(energy.cols());
  const Eigen::Index n = energy.rows();
  for (Eigen::Index c = 0; c < energy.cols(); ++c) {
    const Eigen::VectorXd e = energy.col(c);
    if (n < 2 || !e.allFinite() || e.maxCoeff() - e.minCoeff() < kResolution) {
      out[c] = kNaN;
      continue;
    }
    // sum (E_i - E_{i-1})^2 / sum (E_i - mean E)^2 (Betancourt 2016; Stan and ArviZ).
    const double num = (e.tail(n - 1) - e.head(n - 1)).squaredNorm();
    const double den = (e.array() - e.mean()).square().sum();
    out[c] = num / den;
  }
  return out;
}

ParameterSummary Summarize(const Eigen::MatrixXd& draws, const std::string& name) {
  ParameterSummary s;
  s.name = name;
  const bool finite = draws.size() > 1 && draws.allFinite();
  s.mean = finite ? draws.mean() : kNaN;
  s.sd = finite ? std::sqrt((draws.array() - s.mean).square().sum() / (draws.size() - 1.0)) : kNaN;
  s.q05 = Quantile(draws, 0.05);
  s.q50 = Quantile(draws, 0.5);
  s.q95 = Quantile(draws, 0.95);
  s.rhat = RankRhat(draws);
  s.ess_bulk = EssBulk(draws);
  s.ess_tail = EssTail(draws);
  s.mcse_mean = McseMean(draws);
  s.mcse_sd = McseSd(draws);
  return s;
}

}  // namespace ste::diagnostics
