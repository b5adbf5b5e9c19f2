// The lift's path angle through sin(gamma) = VS / V: CosFromSin is the
// identity cos(asin(s)) (exact for |gamma| < 90 deg), checked in values and in
// Jet derivatives against central finite differences of cos(asin(s)).
#include "ste/physics/drag_polar.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

namespace ste::physics {
namespace {

TEST(CosFromSin, IsCosOfAsinInValueAndDerivative) {
  using J1 = ceres::Jet<double, 1>;
  for (double s = -0.69; s <= 0.69; s += 0.0345) {
    SCOPED_TRACE(s);
    EXPECT_NEAR(CosFromSin(s), std::cos(std::asin(s)), 1e-15);
    const double h = 1e-6;
    const double fd = (std::cos(std::asin(s + h)) - std::cos(std::asin(s - h))) / (2 * h);
    const J1 c = CosFromSin(J1(s, 0));
    EXPECT_NEAR(c.a, std::cos(std::asin(s)), 1e-15);
    EXPECT_NEAR(c.v[0], fd, 1e-8);
  }
}

TEST(LiftCoefficient, FromCosEqualsFromAngle) {
  // A 360 t aircraft at q S = 2.9 MN (about 250 kt CAS, 511 m^2) on a 3 deg path.
  const double gamma = 3.0 * units::kPi / 180.0, mass = 360000.0, qs = 2.9e6;
  const double expected = mass * kG0_mps2 * std::cos(gamma) / qs;  // eq. 12 by hand
  EXPECT_NEAR(LiftCoefficient(mass, gamma, qs), expected, 1e-15);
  EXPECT_NEAR(LiftCoefficientFromCos(mass, CosFromSin(std::sin(gamma)), qs), expected, 1e-15);
}

}  // namespace
}  // namespace ste::physics
