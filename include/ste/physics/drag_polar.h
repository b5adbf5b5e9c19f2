// Quadratic drag polar (paper eq. 3-5) and the total-energy drag coefficient
// (paper eq. 9-13), templated on the scalar type.
#pragma once

#include <cmath>

#include "ste/physics/constants.h"
#include "ste/units.h"

namespace ste::physics {

// k = 1 / (pi A e)  (eq. 5).
template <typename T>
T InducedDragFactor(const T& oswald_e, double aspect_ratio) {
  return T(1.0) / (T(units::kPi * aspect_ratio) * oswald_e);
}

// e = 1 / (pi A k), the inverse of eq. 5.
inline double OswaldFromK(double k, double aspect_ratio) { return 1.0 / (units::kPi * aspect_ratio * k); }

// C_D = C_D0 + k C_L^2  (eq. 4).
template <typename T>
T PolarDragCoefficient(const T& cd0, const T& k, const T& cl) {
  return cd0 + k * cl * cl;
}

// Dynamic pressure times wing area, q S = 0.5 rho V^2 S [N].
template <typename T>
T DynamicPressureArea(const T& rho_kgpm3, const T& tas_mps, double wing_area_m2) {
  return T(0.5 * wing_area_m2) * rho_kgpm3 * tas_mps * tas_mps;
}

// Lift coefficient from the force balance normal to the path (eq. 12):
// C_L = n m g cos(gamma) / (q S), with load factor n (1 in wings-level flight).
template <typename T>
T LiftCoefficientFromCos(const T& mass_kg, const T& cos_gamma, const T& qs_N) {
  return mass_kg * T(kG0_mps2) * cos_gamma / qs_N;
}
template <typename T>
T LiftCoefficient(const T& mass_kg, const T& gamma_rad, const T& qs_N) {
  using std::cos;
  return LiftCoefficientFromCos(mass_kg, T(cos(gamma_rad)), qs_N);
}

// cos(gamma) of a path whose sin(gamma) = VS / V is known, |gamma| < 90 deg:
// sqrt(1 - sin^2), exact, and for the sampler cheaper than cos(asin(.)).
template <typename T>
T CosFromSin(const T& sin_gamma) {
  using std::sqrt;
  return sqrt(T(1.0) - sin_gamma * sin_gamma);
}

// Drag coefficient from the energy balance (eq. 9-11):
// D = T - m a - m g VS / V, C_D = D / (q S).
template <typename T>
T EnergyDragCoefficient(const T& thrust_N, const T& mass_kg, const T& accel_mps2, const T& vs_mps,
                        const T& tas_mps, const T& qs_N) {
  return (thrust_N - mass_kg * (accel_mps2 + T(kG0_mps2) * vs_mps / tas_mps)) / qs_N;
}

}  // namespace ste::physics
