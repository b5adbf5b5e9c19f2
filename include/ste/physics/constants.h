// Physical constants of the International Standard Atmosphere (ISA).
// Paper (Sun et al. 2018) Table V: rho0 = 1.225 kg/m^3, tau0 = 288.15 K,
// g = 9.80665 m/s^2, lambda = -0.0065 K/m, R = 287.05 J/(kg K). We keep R to the
// digits of its definition (R*/M_air = 287.05287) so that rho0 = p0/(R tau0)
// holds to 1e-6; Table V's 287.05 is that value rounded.
#pragma once

#include <cmath>

namespace ste::physics {
inline constexpr double kG0_mps2 = 9.80665;
inline constexpr double kGasConstantAir = 287.05287;  // J/(kg K)
inline constexpr double kHeatCapacityRatio = 1.4;
inline constexpr double kSeaLevelTemp_K = 288.15;
inline constexpr double kSeaLevelPressure_Pa = 101325.0;
inline constexpr double kSeaLevelDensity_kgpm3 = 1.225;
inline constexpr double kLapseRate_K_per_m = -0.0065;
inline constexpr double kTropopause_m = 11000.0;
inline constexpr double kTropopauseTemp_K = 216.65;
inline constexpr double kIsaTopAltitude_m = 20000.0;  // the isothermal layer ends here
// -g / (lambda R): the troposphere pressure exponent (5.25588).
inline constexpr double kTropoPressureExp = -kG0_mps2 / (kLapseRate_K_per_m * kGasConstantAir);

// x^c for a constant exponent c and x > 0. For autodiff scalars exp(c log x)
// costs one exp and one log; pow(x, T(c)) would also differentiate with
// respect to the constant exponent (an extra log and a full-width product).
inline double PowConstant(double x, double c) { return std::pow(x, c); }
template <typename T>
T PowConstant(const T& x, double c) {
  using std::exp;
  using std::log;
  return exp(T(c) * log(x));
}
}  // namespace ste::physics
