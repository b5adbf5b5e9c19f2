// Maximum available thrust of a two-shaft turbofan: Bartel & Young (2008) as
// implemented by OpenAP 2.6.2 (openap/thrust.py). Equations and constants:
// docs/thrust-model.md of the project facts (sections 3-4), cited per function.
//
//   TurbofanThrust thrust(engine, /*n_engines=*/2, /*cruise_height_m=*/11000, /*cruise_mach=*/0.78);
//   double f = thrust.Climb(128.6, 1524.0, 10.16, 0.0);   // N, all engines
//
// In-flight (climb, cruise) thrust scales with the engine's reference *cruise*
// thrust F_cr (engine table value, else Svoboda's 0.2 F00 + 890 N), not with the
// take-off thrust F00; the bypass ratio enters only take-off and idle.
//
// Two forms (ThrustForm):
//  - kExact reproduces OpenAP's NumPy backend to floating point. Kinks: |ROC|
//    at 0, V floor at 10 kt, slope change at 10 000 ft, jump at 30 000 ft.
//  - kSmooth replaces them with OpenAP's CasADi blends (|x| -> sqrt(x^2 + s^2),
//    s = 1e-3 ft/min; max(V, 10 kt) -> soft maximum with s = 0.1 kt; segment
//    switches -> 0.5 (1 + tanh((h - h_b) / (2 s))) with s = 100 ft). Default
//    inside the estimator: gradients exist everywhere.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "ste/physics/atmosphere.h"
#include "ste/units.h"

namespace ste::physics {

enum class ThrustForm { kExact, kSmooth };

// Engine data needed by the thrust model (per engine).
struct EngineSpec {
  std::string name;
  double max_thrust_N = 0.0;     // F00, rated sea-level static take-off thrust
  double bpr = 0.0;              // bypass ratio lambda
  double cruise_thrust_N = 0.0;  // F_cr from the engine table; 0 = not available
  double cruise_mach = 0.0;      // engine cruise Mach; 0 = not available (use aircraft's)
  double fuel_flow_climb_kg_s = 0.0;  // ICAO climb-out (85 %) fuel flow, per engine
};

class TurbofanThrust {
 public:
  TurbofanThrust() = default;
  // @param engine per-engine data; @param n_engines count; @param cruise_height_m
  // reference cruise altitude h_cr; @param aircraft_cruise_mach used when the
  // engine has no cruise Mach. @throw std::invalid_argument on non-positive data.
  TurbofanThrust(const EngineSpec& engine, int n_engines, double cruise_height_m,
                 double aircraft_cruise_mach, ThrustForm form = ThrustForm::kSmooth)
      : engine_(engine), n_engines_(n_engines), cruise_height_m_(cruise_height_m), form_(form) {
    if (engine.max_thrust_N <= 0 || engine.bpr <= 0 || n_engines <= 0 || cruise_height_m <= 0)
      throw std::invalid_argument("TurbofanThrust: engine '" + engine.name +
                                  "' needs positive max_thrust_N, bpr, n_engines and cruise height");
    cruise_mach_ = engine.cruise_mach > 0 ? engine.cruise_mach : aircraft_cruise_mach;
    if (!(cruise_mach_ > 0))
      throw std::invalid_argument("TurbofanThrust: no cruise Mach for engine '" + engine.name + "'");
    // Svoboda (2000): F_cr[lbf] = 200 + 0.2 F00[lbf], i.e. 0.2 F00 + 890 N.
    cruise_thrust_N_ = engine.cruise_thrust_N > 0 ? engine.cruise_thrust_N
                                                  : 0.2 * engine.max_thrust_N + 890.0;
    // B&Y eq. 11-14 coefficients (OpenAP's linear fit of Fig. 5 for G0).
    const double lam = engine.bpr;
    g0_ = 0.0606 * lam + 0.6337;
    c1_ = 0.377 * (1.0 + lam) / std::sqrt((1.0 + 0.82 * lam) * g0_);
    c2_ = 0.23 + 0.19 * std::sqrt(lam);
    ref_ = References<IsaAtmosphere>(0.0);
  }

  ThrustForm form() const { return form_; }
  void set_form(ThrustForm form) { form_ = form; }
  double reference_thrust_N() const { return n_engines_ * cruise_thrust_N_; }
  double cruise_thrust_per_engine_N() const { return cruise_thrust_N_; }
  double cruise_mach() const { return cruise_mach_; }
  int n_engines() const { return n_engines_; }
  const EngineSpec& engine() const { return engine_; }

  // Maximum climb thrust [N], all engines (B&Y eq. 15-19).
  // @param tas_mps true airspeed; @param h_m pressure altitude; @param roc_mps
  // rate of climb (sign ignored); @param dT_K ISA temperature deviation.
  template <typename Atm = IsaAtmosphere, typename T, typename U = double>
  T Climb(const T& tas_mps, const T& h_m, const T& roc_mps, const U& dT_K = 0.0) const {
    const Refs ref = Atm::kReferencePressureDependsOnDeltaT ? References<Atm>(dT_K) : ref_;
    const T p = Atm::Pressure(h_m, dT_K);
    const T tau = Atm::Temperature(h_m, dT_K);
    return ClimbAt(tas_mps, h_m, roc_mps, p, Atm::Density(h_m, dT_K), tau, ref);
  }

  // The same with the air's state given (static pressure, density and
  // temperature at h_m), so a caller that has them does not recompute them;
  // uses the standard-ISA reference quantities.
  template <typename T>
  T ClimbAt(const T& tas_mps, const T& h_m, const T& roc_mps, const T& p_Pa, const T& rho_kgpm3,
            const T& tau_K) const {
    return ClimbAt(tas_mps, h_m, roc_mps, p_Pa, rho_kgpm3, tau_K, ref_);
  }

  // Reference quantities of the in-flight model: p(h_cr), p(10 000 ft) and the
  // CAS of (M_cr, h_cr). With the standard ISA they do not depend on dT.
  struct Refs {
    double p_cr_Pa = 0.0, p10_Pa = 0.0, v_ref_mps = 0.0;
  };

  template <typename T>
  T ClimbAt(const T& tas_mps, const T& h_m, const T& roc_mps, const T& p_Pa, const T& rho_kgpm3, const T& tau_K,
            const Refs& ref) const {
    using std::exp;
    using std::log;
    using std::pow;
    using std::sqrt;
    using std::tanh;
    const T v_floor = T(10.0 * units::kKnot_mps);
    T v, r_fpm;
    const T roc_fpm = roc_mps / T(units::kFootPerMinute_mps);
    if (form_ == ThrustForm::kExact) {
      v = tas_mps > v_floor ? tas_mps : v_floor;    // kink: V floor at 10 kt
      r_fpm = roc_fpm < T(0.0) ? -roc_fpm : roc_fpm;  // kink: |ROC| at 0
    } else {
      const T s_v = T(0.1 * units::kKnot_mps);
      v = T(0.5) * (tas_mps + v_floor + sqrt((tas_mps - v_floor) * (tas_mps - v_floor) + s_v * s_v));
      r_fpm = sqrt(roc_fpm * roc_fpm + T(1e-6));
    }
    const T mach = v / SpeedOfSoundFromTemperature(tau_K);
    const T vc = CasFromState(v, p_Pa, rho_kgpm3);
    const T nu = vc / T(ref.v_ref_mps);
    const T zeta = mach / T(cruise_mach_);
    const T pi = p_Pa / T(ref.p_cr_Pa);
    const double log_pi10 = std::log(ref.p10_Pa / ref.p_cr_Pa);
    const T n = T(2.667e-5) * r_fpm + T(0.8633);
    const T m = T(-0.12043) * nu - T(8.8889e-9) * r_fpm * r_fpm + T(2.4444e-5) * r_fpm + T(0.47379);
    // nu^-0.1 pi^expo is written exp(-0.1 log nu + expo log pi): one exponential
    // per power product instead of two (the thrust is the sampler's hot path).
    const T log_nu_pow = T(-0.1) * log(nu);
    const T expo = n - T(0.355) * nu;
    // Segment 1 (eq. 19): a line in pressure anchored at segment 2's value at 10 000 ft.
    const T seg1 = m * (pi - T(ref.p10_Pa / ref.p_cr_Pa)) + exp(log_nu_pow + expo * T(log_pi10));
    const T h_ft = h_m / T(units::kFoot_m);
    auto seg2 = [&] { return exp(log_nu_pow + expo * log(pi)); };  // eq. 17-18
    auto seg3 = [&] {                                           // eq. 15-16
      const T d = T(-0.4204) * zeta + T(1.0824);
      return d * log(pi) + exp(T(-0.11) * log(zeta));
    };
    T ratio;
    if (form_ == ThrustForm::kExact) {
      if (h_ft > T(30000.0)) {  // jump: segment 3 starts at 30 000 ft
        ratio = seg3();
      } else if (h_ft > T(10000.0)) {  // kink: slope changes at 10 000 ft
        ratio = seg2();
      } else {
        ratio = seg1;
      }
    } else {
      // Logistic blends 0.5 (1 + tanh((h - h_b) / 200 ft)). More than 18 blend
      // widths (3 600 ft) below a boundary the upper weight and its derivative
      // are below 1e-15, so the upper segment is not evaluated there.
      ratio = seg1;
      if (h_ft > T(10000.0 - 3600.0)) {
        const T w10 = T(0.5) * (T(1.0) + tanh((h_ft - T(10000.0)) / T(200.0)));
        T upper = seg2();
        if (h_ft > T(30000.0 - 3600.0)) {
          const T w30 = T(0.5) * (T(1.0) + tanh((h_ft - T(30000.0)) / T(200.0)));
          upper = (T(1.0) - w30) * upper + w30 * seg3();
        }
        ratio = (T(1.0) - w10) * seg1 + w10 * upper;
      }
    }
    return T(reference_thrust_N()) * ratio;
  }

  // Maximum cruise thrust [N]: the climb function with ROC = 0.
  template <typename Atm = IsaAtmosphere, typename T, typename U = double>
  T Cruise(const T& tas_mps, const T& h_m, const U& dT_K = 0.0) const {
    return Climb<Atm>(tas_mps, h_m, T(0.0), dT_K);
  }

  // Take-off thrust [N], all engines (B&Y eq. 11-14): pressure ratio at h_m,
  // Mach with the sea-level speed of sound (as OpenAP does).
  template <typename Atm = IsaAtmosphere, typename T, typename U = double>
  T Takeoff(const T& tas_mps, const T& h_m, const U& dT_K = 0.0) const {
    return TakeoffAt(tas_mps, Atm::Pressure(h_m, dT_K), SpeedOfSound<Atm>(T(0.0), dT_K));
  }

  // The same with the static pressure and the sea-level speed of sound given.
  template <typename T>
  T TakeoffAt(const T& tas_mps, const T& p_Pa, const T& sea_level_sound_mps) const {
    const T delta = p_Pa / T(kSeaLevelPressure_Pa);
    const T mach = tas_mps / sea_level_sound_mps;
    const T a = T(-0.4327) * delta * delta + T(1.3855) * delta + T(0.0472);
    const T z = T(0.9106) * delta * delta * delta - T(1.7736) * delta * delta + T(1.8697) * delta;
    const T x = T(0.1377) * delta * delta * delta - T(0.4374) * delta * delta + T(1.3003) * delta;
    const T ratio = a - T(c1_) * z * mach + T(c2_) * x * mach * mach;
    return T(n_engines_ * engine_.max_thrust_N) * ratio;
  }

  // Descent idle thrust [N]: kIdleFraction of the take-off formula at (tas, h) (OpenAP since 2024).
  static constexpr double kIdleFraction = 0.07;
  template <typename Atm = IsaAtmosphere, typename T, typename U = double>
  T DescentIdle(const T& tas_mps, const T& h_m, const U& dT_K = 0.0) const {
    return T(kIdleFraction) * Takeoff<Atm>(tas_mps, h_m, dT_K);
  }
  // The same with the static pressure given, in the standard ISA (the sea-level
  // speed of sound of dT = 0), as the estimator's idle descent evaluates it.
  template <typename T>
  T DescentIdleAt(const T& tas_mps, const T& p_Pa) const {
    return T(kIdleFraction) * TakeoffAt(tas_mps, p_Pa, T(SpeedOfSound<IsaAtmosphere>(0.0, 0.0)));
  }

  template <typename Atm, typename U>
  Refs References(const U& dT_K) const {
    const double dt = Scalar(dT_K);
    Refs r;
    r.p_cr_Pa = Atm::Pressure(cruise_height_m_, dt);
    r.p10_Pa = Atm::Pressure(10000.0 * units::kFoot_m, dt);
    const double tas_ref = cruise_mach_ * SpeedOfSound<Atm>(cruise_height_m_, dt);
    r.v_ref_mps = TasToCas<Atm>(tas_ref, cruise_height_m_, dt);
    return r;
  }

 private:
  static double Scalar(double x) { return x; }
  template <typename J>
  static double Scalar(const J& x) { return x.a; }  // Jet value part (reference only)

  EngineSpec engine_;
  int n_engines_ = 0;
  double cruise_height_m_ = 0.0;
  double cruise_mach_ = 0.0;
  double cruise_thrust_N_ = 0.0;
  double g0_ = 0.0, c1_ = 0.0, c2_ = 0.0;
  ThrustForm form_ = ThrustForm::kSmooth;
  Refs ref_;
};

inline const char* ToString(ThrustForm f) { return f == ThrustForm::kExact ? "exact" : "smooth"; }
inline bool FromString(const std::string& s, ThrustForm* f) {
  if (s == "exact") { *f = ThrustForm::kExact; return true; }
  if (s == "smooth") { *f = ThrustForm::kSmooth; return true; }
  return false;
}

}  // namespace ste::physics
