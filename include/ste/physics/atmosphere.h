// International Standard Atmosphere, 0-20 km, and airspeed conversions.
//
// All functions are templates on the scalar type so the same code serves
// doubles, ceres::Jet and the sampler's gradients. Input altitude is the
// *pressure* altitude h_m [m]; a temperature deviation dT_K shifts temperature
// and leaves pressure at that pressure altitude unchanged (the real-world
// convention, unlike OpenAP's, see OpenapAtmosphere below).
//
//   using namespace ste::physics;
//   double rho = IsaAtmosphere::Density(3048.0, 0.0);        // 0.9046 kg/m^3
//   double tas = CasToTas<IsaAtmosphere>(128.6, 3048.0, 0.0); // 250 kt CAS -> m/s TAS
//
// Kinks (named, as value branches; Jets compare their value part):
//   - 11 000 m tropopause: temperature lapse rate jumps from -6.5 K/km to 0.
// Valid for 0 <= h_m <= 20 000 m. Callers guard the domain at the data
// boundary (trajectory preprocessing); nothing is clamped here.
#pragma once

#include <cmath>

#include "ste/physics/constants.h"

namespace ste::physics {

// Standard ISA (troposphere + isothermal layer to 20 km), paper eq. 14 generalised.
struct IsaAtmosphere {
  // Standard temperature [K] at pressure altitude h_m, without deviation.
  template <typename T>
  static T StandardTemperature(const T& h_m) {
    if (h_m < T(kTropopause_m)) return T(kSeaLevelTemp_K) + T(kLapseRate_K_per_m) * h_m;
    return T(kTropopauseTemp_K);
  }

  // Static air temperature [K].
  template <typename T, typename U>
  static T Temperature(const T& h_m, const U& dT_K) {
    return StandardTemperature(h_m) + dT_K;
  }

  // Static pressure [Pa] at pressure altitude h_m (independent of dT by definition).
  template <typename T, typename U = double>
  static T Pressure(const T& h_m, const U& /*dT_K*/ = 0.0) {
    using std::exp;
    if (h_m < T(kTropopause_m)) {
      return T(kSeaLevelPressure_Pa) *
             PowConstant(T(1.0) + T(kLapseRate_K_per_m / kSeaLevelTemp_K) * h_m, kTropoPressureExp);
    }
    return T(kTropopausePressure_Pa()) *
           exp(-T(kG0_mps2 / (kGasConstantAir * kTropopauseTemp_K)) * (h_m - T(kTropopause_m)));
  }

  // Air density [kg/m^3].
  template <typename T, typename U>
  static T Density(const T& h_m, const U& dT_K) {
    return Pressure(h_m) / (T(kGasConstantAir) * Temperature(h_m, dT_K));
  }

  // Pressure at the tropopause [Pa] (22 632 Pa).
  static double kTropopausePressure_Pa() {
    static const double p = kSeaLevelPressure_Pa *
                            std::pow(kTropopauseTemp_K / kSeaLevelTemp_K, kTropoPressureExp);
    return p;
  }

  static constexpr bool kReferencePressureDependsOnDeltaT = false;
};

// Geometric climb rate dz/dt [m/s] from the pressure-altitude rate dh/dt at pressure
// altitude h_m in air of temperature tau_K. Hydrostatic balance gives dp = -rho g dz and,
// by the definition of pressure altitude, dp = -rho_std(h) g dh at the same pressure, so
// dz/dh = rho_std / rho = tau / T_std(h): in air 15 K warmer than standard an aircraft
// climbs about 5 % faster than its barometric altimeter shows, and the potential energy
// it gains (m g dz) is that much larger.
template <typename T>
T GeometricClimbRate(const T& pressure_rate_mps, const T& tau_K, const T& h_m) {
  return pressure_rate_mps * tau_K / IsaAtmosphere::StandardTemperature(h_m);
}

// OpenAP 2.6.2's atmosphere (openap/aero.py), kept only to reproduce OpenAP's
// thrust numbers in tests. Differences from IsaAtmosphere: density from a
// rounded exponent (4.256848) and a 6341.552 m scale height above 11 km, and a
// temperature deviation that shifts sea-level *pressure* (p(0) = rho0 R (T0 + dT)).
// Its dT clip to [-25, +15] K is not reproduced: callers pass dT inside that range.
struct OpenapAtmosphere {
  template <typename T, typename U>
  static T Temperature(const T& h_m, const U& dT_K) {
    const T t_tropo = T(kSeaLevelTemp_K) + dT_K + T(kLapseRate_K_per_m) * h_m;
    const T t_strat = T(kTropopauseTemp_K) + dT_K;
    return t_tropo > t_strat ? t_tropo : t_strat;  // kink: tropopause
  }
  template <typename T, typename U>
  static T Density(const T& h_m, const U& dT_K) {
    using std::exp;
    const T t = Temperature(h_m, dT_K);
    T rho = T(kSeaLevelDensity_kgpm3) * PowConstant(t / (T(kSeaLevelTemp_K) + dT_K), 4.256848030018761);
    if (h_m > T(kTropopause_m)) rho *= exp(-(h_m - T(kTropopause_m)) / T(6341.552161));
    return rho;
  }
  template <typename T, typename U = double>
  static T Pressure(const T& h_m, const U& dT_K = 0.0) {
    return Density(h_m, dT_K) * T(kGasConstantAir) * Temperature(h_m, dT_K);
  }
  static constexpr bool kReferencePressureDependsOnDeltaT = true;
};

// Speed of sound [m/s] at temperature t_K.
template <typename T>
T SpeedOfSoundFromTemperature(const T& t_K) {
  using std::sqrt;
  return sqrt(T(kHeatCapacityRatio * kGasConstantAir) * t_K);
}

// Speed of sound [m/s] at pressure altitude h_m with deviation dT_K.
template <typename Atm = IsaAtmosphere, typename T, typename U>
T SpeedOfSound(const T& h_m, const U& dT_K) {
  return SpeedOfSoundFromTemperature(Atm::Temperature(h_m, dT_K));
}

// Mach number of true airspeed tas_mps at (h_m, dT_K).
template <typename Atm = IsaAtmosphere, typename T, typename U>
T TasToMach(const T& tas_mps, const T& h_m, const U& dT_K) {
  return tas_mps / SpeedOfSound<Atm>(h_m, dT_K);
}

// True airspeed [m/s] of Mach number mach at (h_m, dT_K).
template <typename Atm = IsaAtmosphere, typename T, typename U>
T MachToTas(const T& mach, const T& h_m, const U& dT_K) {
  return mach * SpeedOfSound<Atm>(h_m, dT_K);
}

// Calibrated airspeed [m/s] from true airspeed and the air's static pressure and
// density (isentropic compressible flow; x^3.5 written as x^3 sqrt(x)).
template <typename T>
T CasFromState(const T& tas_mps, const T& p_Pa, const T& rho_kgpm3) {
  using std::sqrt;
  const T x = T(1.0) + rho_kgpm3 * tas_mps * tas_mps / (T(7.0) * p_Pa);
  const T qc = p_Pa * (x * x * x * sqrt(x) - T(1.0));
  return sqrt(T(7.0 * kSeaLevelPressure_Pa / kSeaLevelDensity_kgpm3) *
              (PowConstant(qc / T(kSeaLevelPressure_Pa) + T(1.0), 2.0 / 7.0) - T(1.0)));
}

// Calibrated airspeed [m/s] from true airspeed at (h_m, dT_K).
template <typename Atm = IsaAtmosphere, typename T, typename U>
T TasToCas(const T& tas_mps, const T& h_m, const U& dT_K) {
  return CasFromState(tas_mps, Atm::Pressure(h_m, dT_K), Atm::Density(h_m, dT_K));
}

// True airspeed [m/s] from calibrated airspeed (inverse of TasToCas).
template <typename Atm = IsaAtmosphere, typename T, typename U>
T CasToTas(const T& cas_mps, const T& h_m, const U& dT_K) {
  using std::sqrt;
  const T p = Atm::Pressure(h_m, dT_K);
  const T rho = Atm::Density(h_m, dT_K);
  const T qc = T(kSeaLevelPressure_Pa) *
               (PowConstant(T(1.0) + T(kSeaLevelDensity_kgpm3 / (7.0 * kSeaLevelPressure_Pa)) * cas_mps * cas_mps,
                           3.5) -
                T(1.0));
  return sqrt(T(7.0) * p / rho * (PowConstant(qc / p + T(1.0), 2.0 / 7.0) - T(1.0)));
}

}  // namespace ste::physics
