// Smooth paths s_j(t) through shared knots t_i with values s_j(t_i): cubic
// Hermite with finite-difference (Catmull-Rom) slopes inside, one-sided slopes
// at the ends, and straight lines beyond the ends (the end slopes), so each s_j
// is C1 on all of R. They describe how the posterior's conditional mode moves
// along one coordinate (SteLogDensity::SetShearAlongE); the knots are shared,
// so the basis at t is computed once for all paths.
//
//   model::ShearPaths p({-1, 0, 1}, {{0.2, 0.0, -0.1}, {1, 2, 3}});
//   std::vector<double> v, slope;
//   p.Evaluate(0.5, &v, &slope);   // v[j] = s_j(0.5), slope[j] = s_j'(0.5)
#pragma once

#include <stdexcept>
#include <vector>

namespace ste::model {

class ShearPaths {
 public:
  ShearPaths() = default;
  // @throw std::invalid_argument unless there are >= 2 strictly increasing,
  // finite knots and every path has one finite value per knot.
  ShearPaths(std::vector<double> knots, const std::vector<std::vector<double>>& values);

  int size() const { return static_cast<int>(values_.size()); }
  bool empty() const { return values_.empty(); }
  // s_j(t) into (*value)[j] and, if slope is not null, s_j'(t) into (*slope)[j].
  void Evaluate(double t, std::vector<double>* value, std::vector<double>* slope) const;

 private:
  std::vector<double> knots_;
  std::vector<std::vector<double>> values_, slopes_;  // per path, per knot
};

}  // namespace ste::model
