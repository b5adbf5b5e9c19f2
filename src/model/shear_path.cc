#include "ste/model/shear_path.h"

#include <algorithm>
#include <cmath>

namespace ste::model {

ShearPaths::ShearPaths(std::vector<double> knots, const std::vector<std::vector<double>>& values)
    : knots_(std::move(knots)), values_(values) {
  const size_t n = knots_.size();
  if (n < 2) throw std::invalid_argument("ShearPaths: need at least 2 knots");
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(knots_[i])) throw std::invalid_argument("ShearPaths: knots must be finite");
    if (i > 0 && !(knots_[i] > knots_[i - 1])) throw std::invalid_argument("ShearPaths: knots must increase");
  }
  slopes_.resize(values_.size());
  for (size_t j = 0; j < values_.size(); ++j) {
    const std::vector<double>& v = values_[j];
    if (v.size() != n) throw std::invalid_argument("ShearPaths: one value per knot and path");
    for (double x : v)
      if (!std::isfinite(x)) throw std::invalid_argument("ShearPaths: values must be finite");
    std::vector<double>& s = slopes_[j];
    s.resize(n);
    s[0] = (v[1] - v[0]) / (knots_[1] - knots_[0]);
    s[n - 1] = (v[n - 1] - v[n - 2]) / (knots_[n - 1] - knots_[n - 2]);
    for (size_t i = 1; i + 1 < n; ++i) s[i] = (v[i + 1] - v[i - 1]) / (knots_[i + 1] - knots_[i - 1]);
  }
}

void ShearPaths::Evaluate(double t, std::vector<double>* value, std::vector<double>* slope) const {
  const size_t n = knots_.size(), m = values_.size();
  value->resize(m);
  if (slope) slope->resize(m);
  if (m == 0) return;
  if (t <= knots_[0] || t >= knots_[n - 1]) {  // straight beyond the ends
    const size_t i = t <= knots_[0] ? 0 : n - 1;
    for (size_t j = 0; j < m; ++j) {
      (*value)[j] = values_[j][i] + slopes_[j][i] * (t - knots_[i]);
      if (slope) (*slope)[j] = slopes_[j][i];
    }
    return;
  }
  const size_t i = static_cast<size_t>(std::upper_bound(knots_.begin(), knots_.end(), t) - knots_.begin()) - 1;
  const double h = knots_[i + 1] - knots_[i], x = (t - knots_[i]) / h;
  const double x2 = x * x, x3 = x2 * x;
  // Hermite basis (values, end slopes scaled by h) and its derivative in t.
  const double h00 = 2 * x3 - 3 * x2 + 1, h10 = h * (x3 - 2 * x2 + x), h01 = -2 * x3 + 3 * x2, h11 = h * (x3 - x2);
  const double d00 = (6 * x2 - 6 * x) / h, d10 = 3 * x2 - 4 * x + 1, d01 = (-6 * x2 + 6 * x) / h, d11 = 3 * x2 - 2 * x;
  for (size_t j = 0; j < m; ++j) {
    const double v0 = values_[j][i], v1 = values_[j][i + 1], s0 = slopes_[j][i], s1 = slopes_[j][i + 1];
    (*value)[j] = h00 * v0 + h10 * s0 + h01 * v1 + h11 * s1;
    if (slope) (*slope)[j] = d00 * v0 + d10 * s0 + d01 * v1 + d11 * s1;
  }
}

}  // namespace ste::model
