// Convergence diagnostics for MCMC draws, as ArviZ 0.23 computes them
// (Vehtari, Gelman, Simpson, Carpenter & Buerkner 2021, "Rank-normalization,
// folding, and localization: an improved R-hat").
//
// Every function takes an Eigen::MatrixXd of draws x chains (one column per
// chain; ArviZ's (chain, draw) transposed) and returns NaN if any value is
// not finite, if the input is constant, or if there are fewer than 4 draws.
//  - SplitRhat:               classic split R-hat (ArviZ method="split")
//  - RankNormalizedSplitRhat: bulk R-hat of the normal scores of the ranks
//  - FoldedSplitRhat:         the same for |x - median(x)| (tails)
//  - RankRhat:                max of the two (ArviZ rhat(method="rank"), default)
//  - EssBulk / EssTail / EssMean / EssQuantile: Geyer initial-monotone-sequence ESS
//    of split chains as ArviZ `_ess` (autocovariance computed directly, lag by lag)
//  - McseMean, McseSd, Quantile (linear interpolation, numpy's default)
//  - Ebfmi: per-chain E-BFMI from the energy__ series (ArviZ bfmi)
// Ranks are fractional (average for ties) over all chains; normal scores use
// Blom's offset: InverseNormalCdf((r - 3/8) / (N - 2 * 3/8 + 1)).
//
// Example:
//   Eigen::MatrixXd x = result.ParameterDraws(0);   // draws x chains
//   ste::diagnostics::ParameterSummary s = ste::diagnostics::Summarize(x, "cd0");
//   if (s.rhat > 1.01 || s.ess_bulk < 400) warn(...);
#pragma once

#include <string>

#include <Eigen/Core>

namespace ste::diagnostics {

// Inverse of the standard normal CDF; Acklam's rational approximation refined by
// one Halley step (|error| ~ 1e-15). Returns -inf at 0, +inf at 1, NaN outside [0, 1].
double InverseNormalCdf(double p);

// Quantile of the chi-square distribution with k degrees of freedom at
// probability p in (0, 1): closed forms for k = 1 (a squared normal quantile)
// and k = 2 (-2 log(1 - p)), Newton on the regularised incomplete gamma from
// the Wilson-Hilferty approximation for k >= 3 (to ~1e-12); 0 for k = 0.
double ChiSquareQuantile(double p, int k);

double SplitRhat(const Eigen::MatrixXd& draws);
double RankNormalizedSplitRhat(const Eigen::MatrixXd& draws);
double FoldedSplitRhat(const Eigen::MatrixXd& draws);
double RankRhat(const Eigen::MatrixXd& draws);

double EssBulk(const Eigen::MatrixXd& draws);
// min of the ESS of the 5% and 95% quantile indicators.
double EssTail(const Eigen::MatrixXd& draws);
// ESS of the mean (split chains, no rank transform).
double EssMean(const Eigen::MatrixXd& draws);
// ESS of the indicator I(x <= quantile(x, prob)).
double EssQuantile(const Eigen::MatrixXd& draws, double prob);

double McseMean(const Eigen::MatrixXd& draws);
double McseSd(const Eigen::MatrixXd& draws);

// Quantile of all draws pooled, numpy "linear" method; prob in [0, 1].
double Quantile(const Eigen::MatrixXd& draws, double prob);

// E-BFMI per chain: sum_i (E_i - E_{i-1})^2 / sum_i (E_i - mean(E))^2;
// NaN for a chain with fewer than 2 draws or constant/non-finite energy.
Eigen::VectorXd Ebfmi(const Eigen::MatrixXd& energy);

struct ParameterSummary {
  std::string name;
  double mean = 0, sd = 0, q05 = 0, q50 = 0, q95 = 0;
  double rhat = 0;  // RankRhat
  double ess_bulk = 0, ess_tail = 0;
  double mcse_mean = 0, mcse_sd = 0;
};

ParameterSummary Summarize(const Eigen::MatrixXd& draws, const std::string& name = "");

}  // namespace ste::diagnostics
