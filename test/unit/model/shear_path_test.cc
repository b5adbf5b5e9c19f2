// ShearPaths: the knots are interpolated, the path is C1, the slope is the
// derivative of the value, and lines are reproduced exactly (also beyond the ends).
#include "ste/model/shear_path.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace ste::model {
namespace {

TEST(ShearPaths, InterpolatesTheKnotsAndIsC1) {
  const std::vector<double> t = {-3, -2, -1, 0, 1, 2, 3};
  std::vector<double> a, b;
  for (double x : t) {
    a.push_back(std::sin(x));
    b.push_back(0.3 * x * x - x);
  }
  const ShearPaths p(t, {a, b});
  std::vector<double> v, s, vl, sl, vr, sr;
  for (size_t i = 0; i < t.size(); ++i) {
    p.Evaluate(t[i], &v, &s);
    EXPECT_NEAR(v[0], a[i], 1e-14);
    EXPECT_NEAR(v[1], b[i], 1e-14);
    // Continuity of value and slope across each knot.
    p.Evaluate(t[i] - 1e-9, &vl, &sl);
    p.Evaluate(t[i] + 1e-9, &vr, &sr);
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(vl[j], vr[j], 1e-8);
      EXPECT_NEAR(sl[j], sr[j], 1e-6) << "knot " << i << " path " << j;
    }
  }
  // The slope is the derivative of the value (central differences), inside and beyond the ends.
  for (double x : {-4.0, -2.7, -0.5, 0.25, 1.9, 3.5}) {
    p.Evaluate(x, &v, &s);
    p.Evaluate(x + 1e-6, &vr, nullptr);
    p.Evaluate(x - 1e-6, &vl, nullptr);
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(s[j], (vr[j] - vl[j]) / 2e-6, 1e-6) << x;
  }
}

TEST(ShearPaths, ReproducesLinesExactlyAndQuadraticsInside) {
  const std::vector<double> t = {-2, -1, 0, 1, 2};
  std::vector<double> line, quad;
  for (double x : t) {
    line.push_back(0.5 - 2 * x);
    quad.push_back(x * x);
  }
  const ShearPaths p(t, {line, quad});
  std::vector<double> v, s;
  for (double x : {-5.0, -1.5, 0.3, 1.7, 6.0}) {
    p.Evaluate(x, &v, &s);
    EXPECT_NEAR(v[0], 0.5 - 2 * x, 1e-13) << x;
    EXPECT_NEAR(s[0], -2.0, 1e-13) << x;
  }
  // Catmull-Rom slopes are exact for a quadratic at interior knots, so the
  // interior intervals reproduce it.
  for (double x : {-0.7, 0.3, 0.9}) {
    p.Evaluate(x, &v, &s);
    EXPECT_NEAR(v[1], x * x, 1e-13) << x;
    EXPECT_NEAR(s[1], 2 * x, 1e-12) << x;
  }
}

TEST(ShearPaths, RejectsBadKnots) {
  EXPECT_THROW(ShearPaths({0.0}, {{1.0}}), std::invalid_argument);
  EXPECT_THROW(ShearPaths({0.0, 0.0}, {{1.0, 2.0}}), std::invalid_argument);
  EXPECT_THROW(ShearPaths({0.0, 1.0}, {{1.0}}), std::invalid_argument);
  EXPECT_THROW(ShearPaths({0.0, 1.0}, {{1.0, NAN}}), std::invalid_argument);
}

}  // namespace
}  // namespace ste::model
