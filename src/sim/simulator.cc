// Forward point-mass climb simulator: see include/ste/sim/simulator.h for the model.
#include "ste/sim/simulator.h"
#include "ste/sim/whole_flight.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "ste/physics/atmosphere.h"
#include "ste/sim/effect_counterparts.h"
#include "ste/physics/constants.h"
#include "ste/physics/drag_polar.h"
#include "ste/physics/thrust.h"
#include "ste/units.h"

namespace ste::sim {
namespace {

using physics::IsaAtmosphere;
using physics::kG0_mps2;
using units::kDeg_rad;
using units::kFoot_m;
using units::kFootPerMinute_mps;
using units::kKnot_mps;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEarthRadius_m = kFlatEarthRadius_m;
constexpr double kTwoPi = 6.283185307179586476925286766559;
// ICAO engine certification: the climb-out mode is 85 % of rated thrust.
constexpr double kClimbOutThrustShare = 0.85;
// Fleet schedules stay this far below the type's VMO.
constexpr double kVmoMargin_kt = 10.0;

// ----- Random numbers: raw 64-bit words turned into variates by hand (portable bit for bit).
using Rng = std::mt19937_64;

uint64_t Mix64(uint64_t z) {  // splitmix64 finaliser
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
uint64_t SubSeed(uint64_t seed, uint64_t stream) { return Mix64(Mix64(seed) ^ Mix64(0xA5A5A5A5ULL + stream)); }
double Uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double Uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * Uniform01(rng); }
double StdNormal(Rng& rng) {  // Box-Muller, one variate per call
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

double Quantise(double x, double step, bool on) {
  if (!on || !std::isfinite(x)) return x;
  return std::round(x / step) * step + 0.0;  // + 0.0 turns -0 into +0
}
double WrapTwoPi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a;
}
std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

bool Fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

// dV/dh [1/s] of the TAS of a fixed CAS, exact via a dual number.
double TasOfCas(double cas_mps, double h_m, double dT_K, double* dtas_dh) {
  using J = ceres::Jet<double, 1>;
  const J h(h_m, 0);
  const J v = physics::CasToTas<IsaAtmosphere>(J(cas_mps), h, dT_K);
  if (dtas_dh) *dtas_dh = v.v[0];
  return v.a;
}

// ----- Flight model -----------------------------------------------------------------------

struct State {
  double h = 0, v = 0, m = 0, x = 0, y = 0, psi = 0, z = 0;
};
State Axpy(const State& s, double a, const State& d) {
  State r;
  r.h = s.h + a * d.h; r.v = s.v + a * d.v; r.m = s.m + a * d.m; r.x = s.x + a * d.x;
  r.y = s.y + a * d.y; r.psi = s.psi + a * d.psi; r.z = s.z + a * d.z;
  return r;
}

struct Mode {
  int segment = 0;
  bool flaps = false;
};

// Everything evaluated at one (t, state, mode).
struct Point {
  State rate;
  double thrust_max_N = 0, thrust_N = 0, drag_N = 0, cl = 0, cd = 0, cd0 = 0, k = 0;
  double vs_mps = 0, hdot_mps = 0, accel_mps2 = 0, wind_accel_mps2 = 0, gamma_rad = 0;
  double load_factor = 1, bank_rad = 0, temp_K = 0, rho = 0, cas_mps = 0, mach = 0;
  double wind_along = 0, wind_cross = 0, ve = 0, vn = 0, fuel_flow = 0;
};

class Model {
 public:
  Model(const aircraft::AircraftSpec& ac, const SimOptions& opt, const SpeedSchedule& sched)
      : ac_(ac), opt_(opt), sched_(sched), thrust_(ac.MakeThrust(physics::ThrustForm::kExact)) {
    dT_ = opt.dT_K + opt.effects.temperature_dT_K;
    tf_ = opt.thrust_factor * opt.effects.thrust_level * (1.0 - opt.effects.derate);
    k_ = physics::InducedDragFactor(opt.oswald_e, ac.aspect_ratio);
    wind_dir_ = opt.start_heading_deg * kDeg_rad;  // the wind blows along the initial course
    wind_grad_ = opt.effects.wind_ref_mps / opt.effects.wind_ref_alt_m;
  }

  double dT() const { return dT_; }
  double thrust_factor() const { return tf_; }

  // The drag-coefficient noise at t_rel: one N(0, sd^2) variate per interval,
  // a pure function of (seed, interval index) so that every evaluation inside
  // an interval (integrator stages, iterations) sees the same value.
  double CdNoise(double t_rel) const {
    if (opt_.cd_noise_sd == 0.0) return 0.0;
    const auto i = static_cast<uint64_t>(std::max(0.0, std::floor(t_rel / opt_.cd_noise_interval_s)));
    Rng rng(SubSeed(SubSeed(opt_.seed, 4), i));
    return opt_.cd_noise_sd * StdNormal(rng);
  }
  double k() const { return k_; }

  void StartBank(double t_rel) { bank_t0_ = t_rel; }
  bool bank_started() const { return std::isfinite(bank_t0_); }
  bool HoldingSpeed(const Mode& mode) const {
    return sched_.segments[mode.segment].kind == SpeedSegmentKind::kHoldCas;
  }
  double bank_end() const { return bank_t0_ + 2 * RollTime() + opt_.effects.bank_duration_s; }

  double Bank(double t_rel) const {
    const double phi = opt_.effects.bank_rad;
    if (phi == 0.0 || !bank_started()) return 0.0;
    const double s = t_rel - bank_t0_, tr = RollTime(), dur = opt_.effects.bank_duration_s;
    const double rate = std::copysign(opt_.effects.bank_roll_rate_radps, phi);
    if (s < 0) return 0.0;
    if (s < tr) return rate * s;
    if (s < tr + dur) return phi;
    if (s < 2 * tr + dur) return phi - rate * (s - tr - dur);
    return 0.0;
  }

  // Solves the energy balance at (t, s) in `mode`. Returns false if the aircraft cannot climb.
  bool Evaluate(double t_rel, const State& s, const Mode& mode, Point* p) const {
    const SpeedSegment& seg = sched_.segments[mode.segment];
    const double t_isa = IsaAtmosphere::StandardTemperature(s.h);
    p->temp_K = t_isa + dT_;
    const double theta = p->temp_K / t_isa;  // dz / dh (hydrostatic)
    p->rho = IsaAtmosphere::Density(s.h, dT_);
    const double qs = physics::DynamicPressureArea(p->rho, s.v, ac_.wing_area_m2);
    p->bank_rad = Bank(t_rel);
    p->load_factor = 1.0 / std::cos(p->bank_rad);
    p->cd0 = opt_.cd0 + (mode.flaps ? opt_.effects.config_dcd0 : 0.0);
    p->k = k_ * (mode.flaps ? opt_.effects.config_k_factor : 1.0);
    // Wind: fixed direction, speed linear in pressure altitude.
    const double w = wind_grad_ * s.h;
    p->wind_along = w * std::cos(wind_dir_ - s.psi);
    p->wind_cross = w * std::sin(wind_dir_ - s.psi);
    const bool inertia = opt_.effects.wind_shear_inertia && wind_grad_ != 0.0;
    const double c_along = inertia ? wind_grad_ * std::cos(wind_dir_ - s.psi) : 0.0;  // dW_along/dh
    double dv_dh = 0.0;
    if (seg.kind == SpeedSegmentKind::kHoldCas) TasOfCas(seg.cas_mps, s.h, dT_, &dv_dh);

    const double cd_noise = CdNoise(t_rel);
    double gamma = 0.0, vs = 0.0, hdot = 0.0;
    for (int it = 0; it < 200; ++it) {
      p->thrust_max_N = thrust_.Climb(s.v, s.h, vs, dT_);
      p->thrust_N = tf_ * p->thrust_max_N;
      p->cl = p->load_factor * physics::LiftCoefficient(s.m, gamma, qs);
      p->cd = physics::PolarDragCoefficient(p->cd0, p->k, p->cl) + cd_noise;
      p->drag_N = qs * p->cd;
      const double power = (p->thrust_N - p->drag_N) * s.v;
      const double cg = std::cos(gamma);
      if (seg.kind == SpeedSegmentKind::kHoldCas) {
        // m V (V' hdot + cos(gamma) W' hdot) + m g theta hdot = (T - D) V
        hdot = power / (s.m * (s.v * dv_dh + s.v * cg * c_along + kG0_mps2 * theta));
        p->accel_mps2 = dv_dh * hdot;
      } else {
        const double f = seg.climb_share;
        hdot = f * power / (s.m * kG0_mps2 * theta);
        p->accel_mps2 = (1.0 - f) * power / (s.m * s.v) - cg * c_along * hdot;
      }
      p->wind_accel_mps2 = cg * c_along * hdot;
      const double vs_new = theta * hdot;
      // Without drag noise a climb that stops climbing cannot fly its schedule. With it, a draw that
      // briefly puts the drag above the thrust (where the excess thrust is small, as in the
      // acceleration after FL100) makes the aircraft sink for that interval, as the energy balance
      // says, instead of ending the flight.
      const bool sinking_allowed = cd_noise != 0.0 && std::isfinite(vs_new);
      if (!(vs_new > 0.0 || sinking_allowed) || vs_new >= s.v || vs_new <= -s.v) return false;
      const double gamma_new = std::asin(vs_new / s.v);
      const bool done = std::fabs(gamma_new - gamma) < 1e-14 && std::fabs(vs_new - vs) < 1e-12;
      gamma = gamma_new;
      vs = vs_new;
      if (done) break;
    }
    p->gamma_rad = gamma;
    p->vs_mps = vs;
    p->hdot_mps = hdot;
    p->cas_mps = physics::TasToCas<IsaAtmosphere>(s.v, s.h, dT_);
    p->mach = physics::TasToMach<IsaAtmosphere>(s.v, s.h, dT_);
    // Horizontal motion.
    const double vh = s.v * std::cos(gamma);
    p->ve = vh * std::sin(s.psi) + w * std::sin(wind_dir_);
    p->vn = vh * std::cos(s.psi) + w * std::cos(wind_dir_);
    double psi_rate = kG0_mps2 * std::tan(p->bank_rad) / s.v;
    if (inertia) psi_rate -= wind_grad_ * std::sin(wind_dir_ - s.psi) * hdot / vh;
    // Fuel.
    p->fuel_flow = opt_.effects.fuelburn > 0
                       ? opt_.effects.fuelburn * ac_.engine.fuel_flow_climb_kg_s * p->thrust_N /
                             (kClimbOutThrustShare * ac_.engine.max_thrust_N)
                       : 0.0;
    p->rate.h = hdot;
    p->rate.v = p->accel_mps2;
    p->rate.m = -p->fuel_flow;
    p->rate.x = p->ve;
    p->rate.y = p->vn;
    p->rate.psi = psi_rate;
    p->rate.z = vs;
    return true;
  }

  // Throws with a diagnosis.
  [[noreturn]] void CannotClimb(double t_rel, const State& s, const Mode& mode) const {
    Point p;
    Evaluate(t_rel, s, mode, &p);  // fills thrust and drag of the last iterate
    std::ostringstream msg;
    msg << "SimulateClimb: " << opt_.typecode << " cannot fly the schedule at t = " << t_rel << " s, h = "
        << s.h / kFoot_m << " ft, TAS = " << s.v / kKnot_mps << " kt, mass " << s.m << " kg: thrust "
        << p.thrust_N << " N vs drag " << p.drag_N << " N"
        << (p.thrust_N > p.drag_N ? ": excess power too large for this mass (climb path would be vertical)"
                                  : ": cannot climb (lower the mass, raise thrust_factor, or reduce derate/config drag)");
    throw std::runtime_error(msg.str());
  }

  // Event function of the mode (>= 0 means "switch now"); which = 0 segment end, 1 flap retraction.
  double EventValue(int which, const State& s, const Mode& mode) const {
    if (which == 1) return mode.flaps ? s.h - opt_.effects.config_retract_alt_m : -1.0;
    if (mode.segment + 1 >= static_cast<int>(sched_.segments.size())) return -1.0;
    const SpeedSegment& seg = sched_.segments[mode.segment];
    if (seg.kind == SpeedSegmentKind::kHoldCas) return s.h - seg.end_alt_m;
    return physics::TasToCas<IsaAtmosphere>(s.v, s.h, dT_) - seg.cas_mps;
  }

  // Moves to the next mode while the event condition holds; re-projects V onto a held CAS.
  void ApplyEvents(State* s, Mode* mode) const {
    for (int guard = 0; guard < 64; ++guard) {
      bool changed = false;
      if (EventValue(1, *s, *mode) >= 0) { mode->flaps = false; changed = true; }
      if (EventValue(0, *s, *mode) >= 0) { ++mode->segment; changed = true; }
      if (!changed) break;
    }
    Project(s, *mode);
  }
  void Project(State* s, const Mode& mode) const {
    const SpeedSegment& seg = sched_.segments[mode.segment];
    if (seg.kind == SpeedSegmentKind::kHoldCas) s->v = TasOfCas(seg.cas_mps, s->h, dT_, nullptr);
  }

  bool Rk4(double t, const State& s, double dt, const Mode& mode, State* out) const {
    Point p1, p2, p3, p4;
    if (!Evaluate(t, s, mode, &p1)) return false;
    if (!Evaluate(t + 0.5 * dt, Axpy(s, 0.5 * dt, p1.rate), mode, &p2)) return false;
    if (!Evaluate(t + 0.5 * dt, Axpy(s, 0.5 * dt, p2.rate), mode, &p3)) return false;
    if (!Evaluate(t + dt, Axpy(s, dt, p3.rate), mode, &p4)) return false;
    State r = s;
    const double w = dt / 6.0;
    r = Axpy(r, w, p1.rate);
    r = Axpy(r, 2 * w, p2.rate);
    r = Axpy(r, 2 * w, p3.rate);
    r = Axpy(r, w, p4.rate);
    *out = r;
    return true;
  }

  // One grid step of length dt from t, locating mode switches inside it by bisection.
  void Step(double t, double dt, State* s, Mode* mode) const {
    double done = 0.0;
    for (int guard = 0; guard < 16 && dt - done > 1e-12; ++guard) {
      const double rest = dt - done;
      State trial;
      if (!Rk4(t + done, *s, rest, *mode, &trial)) CannotClimb(t + done, *s, *mode);
      double first = rest;
      int fired = -1;
      for (int which = 0; which < 2; ++which) {
        if (EventValue(which, trial, *mode) < 0) continue;
        double lo = 0.0, hi = rest;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          State st;
          if (!Rk4(t + done, *s, mid, *mode, &st)) CannotClimb(t + done, *s, *mode);
          (EventValue(which, st, *mode) >= 0 ? hi : lo) = mid;
        }
        if (hi < first || fired < 0) { first = hi; fired = which; }
      }
      if (fired < 0) {
        *s = trial;
        Project(s, *mode);
        return;
      }
      State st;
      if (!Rk4(t + done, *s, first, *mode, &st)) CannotClimb(t + done, *s, *mode);
      *s = st;
      done += first;
      ApplyEvents(s, mode);
    }
  }

 private:
  double RollTime() const {
    const double r = opt_.effects.bank_roll_rate_radps;
    return r > 0 ? std::fabs(opt_.effects.bank_rad) / r : 0.0;
  }

  const aircraft::AircraftSpec& ac_;
  const SimOptions& opt_;
  const SpeedSchedule& sched_;
  physics::TurbofanThrust thrust_;
  double dT_ = 0, tf_ = 1, k_ = 0, wind_dir_ = 0, wind_grad_ = 0;
  double bank_t0_ = kNaN;
};

void PushTruth(TruthSeries* tr, double t_epoch, const State& s, const Mode& mode, const Point& p,
               const SimOptions& opt) {
  tr->time_s.push_back(t_epoch);
  tr->altitude_m.push_back(s.h);
  tr->height_m.push_back(s.z);
  tr->tas_mps.push_back(s.v);
  tr->cas_mps.push_back(p.cas_mps);
  tr->mach.push_back(p.mach);
  tr->vs_mps.push_back(p.vs_mps);
  tr->hdot_mps.push_back(p.hdot_mps);
  tr->accel_mps2.push_back(p.accel_mps2);
  tr->wind_accel_mps2.push_back(p.wind_accel_mps2);
  tr->gamma_rad.push_back(p.gamma_rad);
  tr->mass_kg.push_back(s.m);
  tr->fuel_flow_kg_s.push_back(p.fuel_flow);
  tr->thrust_N.push_back(p.thrust_N);
  tr->thrust_max_N.push_back(p.thrust_max_N);
  tr->drag_N.push_back(p.drag_N);
  tr->cl.push_back(p.cl);
  tr->cd.push_back(p.cd);
  tr->cd0.push_back(p.cd0);
  tr->k.push_back(p.k);
  tr->load_factor.push_back(p.load_factor);
  tr->bank_rad.push_back(p.bank_rad);
  tr->heading_rad.push_back(WrapTwoPi(s.psi));
  tr->track_rad.push_back(WrapTwoPi(std::atan2(p.ve, p.vn)));
  tr->groundspeed_mps.push_back(std::hypot(p.ve, p.vn));
  tr->wind_along_mps.push_back(p.wind_along);
  tr->wind_cross_mps.push_back(p.wind_cross);
  tr->temperature_K.push_back(p.temp_K);
  tr->density_kgpm3.push_back(p.rho);
  const double lat0 = opt.start_lat_deg * kDeg_rad;
  tr->latitude_deg.push_back(opt.start_lat_deg + s.y / kEarthRadius_m / kDeg_rad);
  tr->longitude_deg.push_back(opt.start_lon_deg + s.x / (kEarthRadius_m * std::cos(lat0)) / kDeg_rad);
  tr->segment.push_back(mode.segment);
}

// Linear interpolation of a truth column at epoch time t (NaN outside the series).
class TruthInterp {
 public:
  TruthInterp(const TruthSeries& tr, double dt) : tr_(tr), dt_(dt) {}
  bool Locate(double t, size_t* i, double* w) const {
    if (tr_.size() == 0) return false;
    const double u = (t - tr_.time_s[0]) / dt_;
    if (!(u >= -1e-9) || u > static_cast<double>(tr_.size() - 1) + 1e-9) return false;
    size_t k = static_cast<size_t>(std::floor(std::max(u, 0.0)));
    if (k >= tr_.size() - 1) k = tr_.size() >= 2 ? tr_.size() - 2 : 0;
    *i = k;
    *w = tr_.size() >= 2 ? std::min(std::max(u - static_cast<double>(k), 0.0), 1.0) : 0.0;
    return true;
  }
  double At(const std::vector<double>& col, double t) const {
    size_t i; double w;
    if (!Locate(t, &i, &w)) return kNaN;
    if (col.size() < 2) return col[0];
    return col[i] + w * (col[i + 1] - col[i]);
  }
  double AngleAt(const std::vector<double>& col, double t) const {
    size_t i; double w;
    if (!Locate(t, &i, &w)) return kNaN;
    if (col.size() < 2) return col[0];
    double d = std::remainder(col[i + 1] - col[i], kTwoPi);
    return WrapTwoPi(col[i] + w * d);
  }

 private:
  const TruthSeries& tr_;
  double dt_;
};

std::string HexIcao(uint64_t seed) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06x", static_cast<unsigned>(Mix64(seed ^ 0x1CA024ULL) & 0xFFFFFFULL));
  return buf;
}
std::string SimCallsign(uint64_t seed) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "SIM%04u", static_cast<unsigned>(Mix64(seed ^ 0xCA11ULL) % 10000ULL));
  return buf;
}

bool ParseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(*v);
}

std::string Vocabulary() {
  std::string v;
  for (const auto& n : EffectNames()) v += (v.empty() ? "" : ", ") + n;
  return v;
}

}  // namespace

// ----- Speed schedule -------------------------------------------------------------------------

const char* ToString(SpeedSegmentKind kind) {
  return kind == SpeedSegmentKind::kHoldCas ? "hold" : "accelerate";
}
bool FromString(const std::string& s, SpeedSegmentKind* kind) {
  if (s == "hold") { *kind = SpeedSegmentKind::kHoldCas; return true; }
  if (s == "accelerate") { *kind = SpeedSegmentKind::kAccelerate; return true; }
  return false;
}

SpeedSegment SpeedSegment::Hold(double cas_mps, double end_alt_m) {
  SpeedSegment s;
  s.kind = SpeedSegmentKind::kHoldCas;
  s.cas_mps = cas_mps;
  s.end_alt_m = end_alt_m;
  return s;
}
SpeedSegment SpeedSegment::Accelerate(double target_cas_mps, double climb_share) {
  SpeedSegment s;
  s.kind = SpeedSegmentKind::kAccelerate;
  s.cas_mps = target_cas_mps;
  s.climb_share = climb_share;
  return s;
}

SpeedSchedule SpeedSchedule::Default() {
  SpeedSchedule s;
  s.initial_cas_mps = 185.0 * kKnot_mps;
  s.segments = {SpeedSegment::Hold(185.0 * kKnot_mps, 3000.0 * kFoot_m),
                SpeedSegment::Accelerate(250.0 * kKnot_mps, 0.5),
                SpeedSegment::Hold(250.0 * kKnot_mps, 10000.0 * kFoot_m),
                SpeedSegment::Accelerate(300.0 * kKnot_mps, 0.4),
                SpeedSegment::Hold(300.0 * kKnot_mps, std::numeric_limits<double>::infinity())};
  return s;
}

SpeedSchedule SpeedSchedule::Randomised(uint64_t seed) {
  Rng rng(SubSeed(seed, 11));
  const double v0 = Uniform(rng, 175.0, 200.0) * kKnot_mps;
  const double h_acc = Uniform(rng, 2500.0, 4000.0) * kFoot_m;
  const double f1 = Uniform(rng, 0.4, 0.7);
  const double v1 = Uniform(rng, 245.0, 255.0) * kKnot_mps;
  const double h_up = Uniform(rng, 10000.0, 10300.0) * kFoot_m;
  const double v2 = Uniform(rng, 290.0, 320.0) * kKnot_mps;
  const double f2 = Uniform(rng, 0.3, 0.5);
  SpeedSchedule s;
  s.initial_cas_mps = v0;
  s.segments = {SpeedSegment::Hold(v0, h_acc), SpeedSegment::Accelerate(v1, f1),
                SpeedSegment::Hold(v1, h_up), SpeedSegment::Accelerate(v2, f2),
                SpeedSegment::Hold(v2, std::numeric_limits<double>::infinity())};
  return s;
}

bool SpeedSchedule::Validate(std::string* why) const {
  if (!(initial_cas_mps > 10.0 && initial_cas_mps < 400.0))
    return Fail(why, "SpeedSchedule: initial_cas_mps = " + std::to_string(initial_cas_mps) +
                         " must be in (10, 400) m/s");
  if (segments.empty()) return Fail(why, "SpeedSchedule: needs at least one segment");
  double cas = initial_cas_mps, alt = -1e9;
  for (size_t i = 0; i < segments.size(); ++i) {
    const SpeedSegment& s = segments[i];
    const std::string at = "SpeedSchedule: segment " + std::to_string(i) + " (" + ToString(s.kind) + ") ";
    if (!(s.cas_mps > 10.0 && s.cas_mps < 400.0)) return Fail(why, at + "cas_mps must be in (10, 400) m/s");
    if (s.kind == SpeedSegmentKind::kHoldCas) {
      if (std::fabs(s.cas_mps - cas) > 1e-9)
        return Fail(why, at + "holds " + Fmt("%.3f", s.cas_mps / kKnot_mps) + " kt but the CAS reached before it is " +
                             Fmt("%.3f", cas / kKnot_mps) + " kt");
      if (!(s.end_alt_m > alt)) return Fail(why, at + "end_alt_m must increase along the schedule");
      alt = s.end_alt_m;
    } else {
      if (!(s.cas_mps > cas)) return Fail(why, at + "target CAS must exceed the CAS reached before it");
      if (!(s.climb_share > 0.0 && s.climb_share < 1.0)) return Fail(why, at + "climb_share must be in (0, 1)");
      cas = s.cas_mps;
    }
  }
  return true;
}

SpeedSchedule SpeedSchedule::Capped(double max_cas_mps) const {
  SpeedSchedule out;
  out.initial_cas_mps = std::min(initial_cas_mps, max_cas_mps);
  double cas = out.initial_cas_mps;
  for (const auto& s : segments) {
    SpeedSegment c = s;
    if (s.kind == SpeedSegmentKind::kAccelerate) {
      c.cas_mps = std::min(s.cas_mps, max_cas_mps);
      if (!(c.cas_mps > cas)) continue;  // nothing left to accelerate
      cas = c.cas_mps;
    } else {
      c.cas_mps = cas;
      // Merge consecutive holds (their CAS became equal).
      if (!out.segments.empty() && out.segments.back().kind == SpeedSegmentKind::kHoldCas) {
        out.segments.back().end_alt_m = c.end_alt_m;
        continue;
      }
    }
    out.segments.push_back(c);
  }
  if (out.segments.empty()) out.segments.push_back(SpeedSegment::Hold(cas, std::numeric_limits<double>::infinity()));
  return out;
}

std::string SpeedSchedule::Describe() const {
  std::string out = "start " + Fmt("%.1f", initial_cas_mps / kKnot_mps) + " kt";
  for (const auto& s : segments) {
    if (s.kind == SpeedSegmentKind::kHoldCas) {
      out += "; hold " + Fmt("%.1f", s.cas_mps / kKnot_mps) + " kt" +
             (std::isfinite(s.end_alt_m) ? " to " + Fmt("%.0f", s.end_alt_m / kFoot_m) + " ft" : "");
    } else {
      out += "; accelerate to " + Fmt("%.1f", s.cas_mps / kKnot_mps) + " kt (f=" + Fmt("%.2f", s.climb_share) + ")";
    }
  }
  return out;
}

// ----- Observation options --------------------------------------------------------------------

const char* ToString(LagStream s) {
  switch (s) {
    case LagStream::kVelocity: return "velocity";
    case LagStream::kVerticalRate: return "vertical_rate";
    case LagStream::kGroundspeed: return "groundspeed";
    case LagStream::kAltitude: return "altitude";
  }
  return "velocity";
}
bool FromString(const std::string& s, LagStream* out) {
  for (LagStream v : {LagStream::kVelocity, LagStream::kVerticalRate, LagStream::kGroundspeed, LagStream::kAltitude}) {
    if (s == ToString(v)) { *out = v; return true; }
  }
  return false;
}

bool ObservationOptions::Validate(std::string* why) const {
  if (!(interval_jitter_s >= 0)) return Fail(why, "ObservationOptions: interval_jitter_s must be >= 0");
  if (!(gap_probability >= 0 && gap_probability <= 1))
    return Fail(why, "ObservationOptions: gap_probability must be in [0, 1]");
  if (!(gap_min_s >= 0 && gap_max_s >= gap_min_s))
    return Fail(why, "ObservationOptions: need 0 <= gap_min_s <= gap_max_s");
  for (double s : {sigma_altitude_ft, sigma_groundspeed_kt, sigma_vertical_rate_fpm, sigma_track_deg,
                   sigma_position_m, sigma_tas_kt, sigma_temperature_K})
    if (!(s >= 0 && std::isfinite(s))) return Fail(why, "ObservationOptions: noise sigmas must be finite and >= 0");
  for (double s : {altitude_step_ft, groundspeed_step_kt, vertical_rate_step_fpm, track_step_deg, tas_step_kt,
                   temperature_step_K, roll_step_deg})
    if (!(s > 0 && std::isfinite(s))) return Fail(why, "ObservationOptions: quantisation steps must be > 0");
  return true;
}

// ----- Effects --------------------------------------------------------------------------------

const std::vector<std::string>& EffectNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const EffectCounterpart& c : EffectCounterparts()) v.push_back(c.name);
    return v;
  }();
  return names;
}

bool Effects::any() const { return !ActiveNames().empty(); }

std::vector<std::string> Effects::ActiveNames() const {
  std::vector<std::string> n;
  for (const EffectCounterpart& c : EffectCounterparts())
    if (c.active(*this)) n.push_back(c.name);
  return n;
}

bool Effects::Validate(std::string* why) const {
  if (!std::isfinite(wind_ref_mps) || std::fabs(wind_ref_mps) > 100)
    return Fail(why, "Effects: wind must be finite with |wind| <= 194 kt (100 m/s)");
  if (!(wind_ref_alt_m > 0)) return Fail(why, "Effects: wind reference altitude must be > 0");
  if (!(std::fabs(temperature_dT_K) <= 40)) return Fail(why, "Effects: temperature deviation must be in [-40, 40] K");
  if (!(derate >= 0 && derate < 1)) return Fail(why, "Effects: derate must be in [0, 1)");
  if (!(thrust_level >= 0.5 && thrust_level <= 2)) return Fail(why, "Effects: thrust level must be in [0.5, 2]");
  if (!(std::fabs(bank_rad) < 60 * kDeg_rad)) return Fail(why, "Effects: |bank| must be below 60 deg");
  if (!(bank_duration_s >= 0 && std::isfinite(bank_duration_s))) return Fail(why, "Effects: bank duration must be >= 0 s");
  if (!(bank_roll_rate_radps >= 0 && std::isfinite(bank_roll_rate_radps)))
    return Fail(why, "Effects: bank roll rate must be >= 0");
  if (!(config_dcd0 >= 0 && config_dcd0 <= 0.2)) return Fail(why, "Effects: config dCD0 must be in [0, 0.2]");
  if (!(config_k_factor > 0 && config_k_factor <= 2)) return Fail(why, "Effects: config k factor must be in (0, 2]");
  if (!std::isfinite(config_retract_alt_m)) return Fail(why, "Effects: config retraction altitude must be finite");
  if (!(fuelburn >= 0 && fuelburn <= 10)) return Fail(why, "Effects: fuelburn multiplier must be in [0, 10]");
  if (!(lag_s >= 0 && lag_s <= 60)) return Fail(why, "Effects: lag must be in [0, 60] s");
  return true;
}

bool ParseEffect(const std::string& spec, Effects* e, std::string* why) {
  const std::string ctx = "effect '" + spec + "': ";
  const std::string vocab = " (effects: " + Vocabulary() + "; syntax name=value[,key=value...])";
  std::vector<std::string> parts;
  {
    std::string cur;
    for (char c : spec) {
      if (c == ',') { parts.push_back(cur); cur.clear(); } else if (c != ' ') { cur += c; }
    }
    parts.push_back(cur);
  }
  auto split = [](const std::string& p, std::string* k, std::string* v) {
    const size_t eq = p.find('=');
    if (eq == std::string::npos) return false;
    *k = p.substr(0, eq);
    *v = p.substr(eq + 1);
    return true;
  };
  std::string name, val;
  if (!split(parts[0], &name, &val)) return Fail(why, ctx + "expected name=value" + vocab);
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const EffectCounterpart* counterpart = FindEffectCounterpart(name);
  if (!counterpart) return Fail(why, ctx + "unknown effect '" + name + "'" + vocab);
  double x;
  if (!ParseNumber(val, &x)) return Fail(why, ctx + "magnitude '" + val + "' is not a finite number" + vocab);
  Effects t = *e;
  counterpart->set(x, &t);
  for (size_t i = 1; i < parts.size(); ++i) {
    std::string k, v;
    if (!split(parts[i], &k, &v)) return Fail(why, ctx + "option '" + parts[i] + "' is not key=value" + vocab);
    const EffectCounterpartOption* option = nullptr;
    std::string list;
    for (const EffectCounterpartOption& o : counterpart->options) {
      list += (list.empty() ? "" : ", ") + std::string(o.key);
      if (k == o.key) option = &o;
    }
    if (!option)
      return Fail(why, ctx + "unknown option '" + k + "' for " + name + " (allowed: " + (list.empty() ? "none" : list) + ")");
    std::string bad_value;
    if (!option->Set(v, &t, &bad_value))
      return Fail(why, ctx + (option->parse ? "" : "option " + k + " ") + bad_value);
  }
  std::string bad;
  if (!t.Validate(&bad)) return Fail(why, ctx + bad);
  *e = t;
  return true;
}

// ----- Options --------------------------------------------------------------------------------

bool SimOptions::Validate(std::string* why) const {
  if (typecode.empty()) return Fail(why, "SimOptions: typecode is empty");
  if (!(cd0 > 0 && cd0 < 0.2)) return Fail(why, "SimOptions: cd0 = " + Fmt("%g", cd0) + " must be in (0, 0.2)");
  if (!(oswald_e > 0.3 && oswald_e <= 1.2))
    return Fail(why, "SimOptions: oswald_e = " + Fmt("%g", oswald_e) + " must be in (0.3, 1.2]");
  if (!(mass_kg > 0 && std::isfinite(mass_kg))) return Fail(why, "SimOptions: mass_kg must be > 0");
  if (!(thrust_factor > 0 && thrust_factor <= 1.5)) return Fail(why, "SimOptions: thrust_factor must be in (0, 1.5]");
  if (!(cd_noise_sd >= 0 && cd_noise_sd <= 0.05)) return Fail(why, "SimOptions: cd_noise_sd must be in [0, 0.05]");
  if (!(cd_noise_interval_s > 0 && cd_noise_interval_s <= 600))
    return Fail(why, "SimOptions: cd_noise_interval_s must be in (0, 600] s");
  if (!(std::fabs(dT_K) <= 40)) return Fail(why, "SimOptions: dT_K must be in [-40, 40] K");
  if (!(std::fabs(dT_K + effects.temperature_dT_K) <= 40))
    return Fail(why, "SimOptions: dT_K plus the temperature effect must be in [-40, 40] K");
  if (!(start_alt_ft >= 0 && end_alt_ft > start_alt_ft && end_alt_ft <= 35000))
    return Fail(why, "SimOptions: need 0 <= start_alt_ft < end_alt_ft <= 35000 (below the tropopause)");
  if (!(integration_dt_s > 0 && integration_dt_s <= 1.0)) return Fail(why, "SimOptions: integration_dt_s must be in (0, 1]");
  if (!(obs_interval_s > 0 && obs_interval_s <= 60)) return Fail(why, "SimOptions: obs_interval_s must be in (0, 60]");
  if (!(obs.interval_jitter_s < obs_interval_s))
    return Fail(why, "SimOptions: obs.interval_jitter_s must be below obs_interval_s");
  if (!(max_duration_s > 0)) return Fail(why, "SimOptions: max_duration_s must be > 0");
  if (!(level_off_roc_fpm >= 0 && level_off_roc_fpm <= 3000))
    return Fail(why, "SimOptions: level_off_roc_fpm must be within [0, 3000] (0: climb to end_alt_ft)");
  if (!std::isfinite(start_epoch_s) || start_epoch_s < 0) return Fail(why, "SimOptions: start_epoch_s must be >= 0");
  if (!(std::fabs(start_lat_deg) < 85 && std::fabs(start_lon_deg) <= 180))
    return Fail(why, "SimOptions: start position out of range (|lat| < 85, |lon| <= 180)");
  if (!std::isfinite(start_heading_deg)) return Fail(why, "SimOptions: start_heading_deg must be finite");
  if (!obs.Validate(why)) return false;
  if (!effects.Validate(why)) return false;
  if (!schedule.Validate(why)) return false;
  return true;
}

bool FleetOptions::Validate(std::string* why) const {
  if (typecode.empty()) return Fail(why, "FleetOptions: typecode is empty");
  if (n_flights < 1 || n_flights > 100000) return Fail(why, "FleetOptions: n_flights must be in [1, 100000]");
  if (!std::isnan(cd0) && !(cd0 > 0 && cd0 < 0.2)) return Fail(why, "FleetOptions: cd0 must be in (0, 0.2)");
  if (!std::isnan(oswald_e) && !(oswald_e > 0.3 && oswald_e <= 1.2))
    return Fail(why, "FleetOptions: oswald_e must be in (0.3, 1.2]");
  if (std::isnan(mass_min_kg) != std::isnan(mass_max_kg))
    return Fail(why, "FleetOptions: give both mass_min_kg and mass_max_kg, or neither");
  if (!std::isnan(mass_min_kg) && !(mass_min_kg > 0 && mass_max_kg >= mass_min_kg))
    return Fail(why, "FleetOptions: need 0 < mass_min_kg <= mass_max_kg");
  if (!(flight_spacing_s >= 0)) return Fail(why, "FleetOptions: flight_spacing_s must be >= 0");
  if (whole_flight && !whole.Validate(why)) return false;
  return true;
}

double DefaultCd0(const aircraft::AircraftSpec& ac) { return ac.openap_cd0 > 0 ? ac.openap_cd0 : 0.02; }
double DefaultOswald(const aircraft::AircraftSpec& ac) { return ac.openap_e > 0 ? ac.openap_e : 0.8; }
double OswaldInsideFitPrior(const model::ModelOptions& fit) {
  return fit.e_prior_flat() ? 0.5 * (fit.e_min + fit.e_max) : fit.e_prior_mean;
}
void DefaultMassRange(const aircraft::AircraftSpec& ac, double* lo, double* hi) {
  *lo = ac.oew_kg + 0.3 * (ac.mtow_kg - ac.oew_kg);
  *hi = ac.oew_kg + 0.8 * (ac.mtow_kg - ac.oew_kg);
}

uint64_t FlightSeed(uint64_t seed, int index) {
  return Mix64(Mix64(seed ^ 0x5EED5EEDULL) + 0xD1B54A32D192ED03ULL * (static_cast<uint64_t>(index) + 1ULL));
}

// ----- Simulation -----------------------------------------------------------------------------

namespace {

// The aircraft and the options can be simulated together. @throw std::invalid_argument naming why not.
void CheckCanSimulate(const aircraft::AircraftSpec& ac, const SimOptions& opt_in) {
  std::string why;
  if (!opt_in.Validate(&why)) throw std::invalid_argument("SimulateClimb: " + why);
  std::string a = opt_in.typecode, b = ac.typecode;
  for (auto& c : a) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (auto& c : b) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (a != b)
    throw std::invalid_argument("SimulateClimb: options typecode '" + opt_in.typecode + "' differs from aircraft '" +
                                ac.typecode + "'");
  if (!(ac.wing_area_m2 > 0 && ac.aspect_ratio > 0))
    throw std::invalid_argument("SimulateClimb: aircraft '" + ac.typecode + "' lacks wing area or aspect ratio");
  if (opt_in.effects.fuelburn > 0 && !(ac.engine.fuel_flow_climb_kg_s > 0))
    throw std::invalid_argument("SimulateClimb: fuelburn needs the ICAO climb-out fuel flow of engine '" +
                                ac.engine.name + "', which the database lacks");

}

// The state and mode at the start altitude: speed schedule segments already
// completed there are skipped, and flaps already retracted are up.
void StartState(const SimOptions& opt, const SpeedSchedule& sched, const Model& model, State* state, Mode* mode_out) {
  const double h0 = opt.start_alt_ft * kFoot_m;
  State& s = *state;
  Mode& mode = *mode_out;
  s.h = h0;
  s.z = h0;
  s.m = opt.mass_kg;
  s.psi = opt.start_heading_deg * kDeg_rad;
  s.v = TasOfCas(sched.initial_cas_mps, h0, model.dT(), nullptr);
  mode.flaps = opt.effects.config_dcd0 != 0 || opt.effects.config_k_factor != 1.0;
  {
    // Skip segments already completed at the start (e.g. start above the acceleration altitude).
    for (int guard = 0; guard < 64; ++guard) {
      const SpeedSegment& seg = sched.segments[mode.segment];
      const bool last = mode.segment + 1 >= static_cast<int>(sched.segments.size());
      if (last) break;
      if (seg.kind == SpeedSegmentKind::kHoldCas && h0 >= seg.end_alt_m) { ++mode.segment; continue; }
      break;
    }
    if (sched.segments[mode.segment].kind == SpeedSegmentKind::kHoldCas)
      s.v = TasOfCas(sched.segments[mode.segment].cas_mps, h0, model.dT(), nullptr);
    if (mode.flaps && h0 >= opt.effects.config_retract_alt_m) mode.flaps = false;
  }
}

// The truth, on the grid t_k = k dt from the start to above the end altitude,
// with the effects' times recorded. @throw std::runtime_error if the type
// cannot fly the schedule or does not reach the end altitude in time.
void IntegrateClimb(const SimOptions& opt, Model& model, State s, Mode mode, SimulatedFlight* out) {
  const double h_end = opt.end_alt_ft * kFoot_m;
  EffectRecord& rec = out->effects;
  // Integrate on the grid t_k = k dt.
  const double dt = opt.integration_dt_s;
  TruthSeries& tr = out->truth;
  bool was_flaps = mode.flaps;
  for (long k = 0;; ++k) {
    const double t_rel = static_cast<double>(k) * dt;
    if (opt.effects.bank_rad != 0 && !model.bank_started() && s.h >= rec.bank_trigger_alt_m) {
      model.StartBank(t_rel);
      rec.bank_start_s = opt.start_epoch_s + t_rel;
      rec.bank_end_s = opt.start_epoch_s + model.bank_end();
    }
    Point p;
    if (!model.Evaluate(t_rel, s, mode, &p)) model.CannotClimb(t_rel, s, mode);
    PushTruth(&tr, opt.start_epoch_s + t_rel, s, mode, p, opt);
    if (was_flaps && !mode.flaps) {
      rec.config_retract_time_s = opt.start_epoch_s + t_rel;  // first grid point with flaps up
      was_flaps = false;
    }
    if (s.h > h_end) break;
    if (opt.level_off_roc_fpm > 0 && s.h > kLevelOffFloor_ft * kFoot_m && model.HoldingSpeed(mode) &&
        p.vs_mps < opt.level_off_roc_fpm * kFootPerMinute_mps) {  // not in an acceleration of the schedule
      out->options.end_alt_ft = s.h / kFoot_m;  // its ceiling today
      break;
    }
    if (t_rel > opt.max_duration_s) {
      throw std::runtime_error("SimulateClimb: " + opt.typecode + " did not reach " + Fmt("%.0f", opt.end_alt_ft) +
                               " ft within max_duration_s = " + Fmt("%.0f", opt.max_duration_s) + " s (at " +
                               Fmt("%.0f", s.h / kFoot_m) + " ft)");
    }
    model.Step(t_rel, dt, &s, &mode);
  }
  rec.fuel_burnt_kg = tr.mass_kg.front() - tr.mass_kg.back();
}

// The ADS-B (and optional Mode S) observations of the truth: irregular
// updates with jitter and gaps, noise, quantisation and a stream's lag. A
// fixed number of draws per update, so that options leave the other draws alone.
void ObserveClimb(const aircraft::AircraftSpec& ac, const SimOptions& opt, Rng& rng_obs, SimulatedFlight* out) {
  const TruthSeries& tr = out->truth;
  const double dt = opt.integration_dt_s;
  const ObservationOptions& o = opt.obs;
  const bool q = o.quantise;
  TruthInterp interp(tr, dt);
  trajectory::RawTrajectory& raw = out->observed;
  raw.typecode = ac.typecode;
  raw.icao24 = opt.icao24;
  raw.callsign = opt.callsign;
  const double t_first = tr.time_s.front(), t_last = tr.time_s.back();
  const double lag = opt.effects.lag_s;
  const LagStream ls = opt.effects.lag_stream;
  const double lag_alt = ls == LagStream::kAltitude ? lag : 0.0;
  const double lag_vr = (ls == LagStream::kVelocity || ls == LagStream::kVerticalRate) ? lag : 0.0;
  const double lag_gs = (ls == LagStream::kVelocity || ls == LagStream::kGroundspeed) ? lag : 0.0;
  const double lag_trk = ls == LagStream::kVelocity ? lag : 0.0;
  const double lat0 = opt.start_lat_deg * kDeg_rad;
  long t_ms = 0;  // observation times on a 1 ms grid relative to the (whole-second) start
  for (int row = 0;; ++row) {
    const double t = t_first + static_cast<double>(t_ms) / 1000.0;
    if (t > t_last + 1e-9) break;
    // Fixed number of draws per update (independent of options).
    const double u_jit = Uniform01(rng_obs), u_gap = Uniform01(rng_obs), u_len = Uniform01(rng_obs);
    const double z_alt = StdNormal(rng_obs), z_gs = StdNormal(rng_obs), z_vr = StdNormal(rng_obs);
    const double z_trk = StdNormal(rng_obs), z_x = StdNormal(rng_obs), z_y = StdNormal(rng_obs);
    const double z_tas = StdNormal(rng_obs), z_tmp = StdNormal(rng_obs);

    raw.line.push_back(row + 2);  // header on line 1
    raw.time_s.push_back(t);
    const double alt_ft = interp.At(tr.altitude_m, t - lag_alt) / kFoot_m + o.sigma_altitude_ft * z_alt;
    raw.altitude_m.push_back(Quantise(alt_ft, o.altitude_step_ft, q) * kFoot_m);
    const double gs_kt = interp.At(tr.groundspeed_mps, t - lag_gs) / kKnot_mps + o.sigma_groundspeed_kt * z_gs;
    raw.groundspeed_mps.push_back(Quantise(gs_kt, o.groundspeed_step_kt, q) * kKnot_mps);
    const double vr_fpm = interp.At(tr.hdot_mps, t - lag_vr) / kFootPerMinute_mps + o.sigma_vertical_rate_fpm * z_vr;
    raw.vertical_rate_mps.push_back(Quantise(vr_fpm, o.vertical_rate_step_fpm, q) * kFootPerMinute_mps);
    double trk_deg = interp.AngleAt(tr.track_rad, t - lag_trk) / kDeg_rad + o.sigma_track_deg * z_trk;
    trk_deg = Quantise(trk_deg, o.track_step_deg, q);
    if (std::isfinite(trk_deg)) {
      trk_deg = std::fmod(trk_deg, 360.0);
      if (trk_deg < 0) trk_deg += 360.0;
      if (trk_deg >= 360.0) trk_deg -= 360.0;
    }
    raw.track_rad.push_back(trk_deg * kDeg_rad);
    raw.latitude_deg.push_back(interp.At(tr.latitude_deg, t) + o.sigma_position_m * z_y / kEarthRadius_m / kDeg_rad);
    raw.longitude_deg.push_back(interp.At(tr.longitude_deg, t) +
                                o.sigma_position_m * z_x / (kEarthRadius_m * std::cos(lat0)) / kDeg_rad);
    if (o.tas) {
      const double tas_kt = interp.At(tr.tas_mps, t) / kKnot_mps + o.sigma_tas_kt * z_tas;
      raw.tas_mps.push_back(Quantise(tas_kt, o.tas_step_kt, q) * kKnot_mps);
    }
    if (o.temperature) {
      // Mode S (BDS 4,4) encodes Celsius in 0.25 degC steps.
      const double t_c = interp.At(tr.temperature_K, t) - 273.15 + o.sigma_temperature_K * z_tmp;
      raw.temperature_K.push_back(Quantise(t_c, o.temperature_step_K, q) + 273.15);
    }
    if (o.roll)  // quantised only: a noise draw here would change every other simulated column
      raw.roll_rad.push_back(Quantise(interp.At(tr.bank_rad, t) / kDeg_rad, o.roll_step_deg, q) * kDeg_rad);
    out->mass_at_obs_kg.push_back(interp.At(tr.mass_kg, t));

    double step_s = opt.obs_interval_s + o.interval_jitter_s * (2.0 * u_jit - 1.0);
    if (u_gap < o.gap_probability) step_s += o.gap_min_s + (o.gap_max_s - o.gap_min_s) * u_len;
    t_ms += std::max(1L, std::lround(step_s * 1000.0));
  }
}

}  // namespace

SimulatedFlight SimulateClimb(const aircraft::AircraftSpec& ac, const SimOptions& opt_in) {
  CheckCanSimulate(ac, opt_in);
  SimulatedFlight out;
  out.options = opt_in;
  SimOptions& opt = out.options;
  opt.typecode = ac.typecode;
  if (opt.icao24.empty()) opt.icao24 = HexIcao(opt.seed);
  if (opt.callsign.empty()) opt.callsign = SimCallsign(opt.seed);
  opt.start_epoch_s = std::round(opt.start_epoch_s);
  out.schedule = opt.schedule;
  const SpeedSchedule& sched = out.schedule;

  Rng rng_obs(SubSeed(opt.seed, 1));
  Rng rng_eff(SubSeed(opt.seed, 2));

  Model model(ac, opt, sched);
  out.k = model.k();
  EffectRecord& rec = out.effects;
  rec.effects = opt.effects;
  rec.total_dT_K = model.dT();
  rec.thrust_factor_effective = model.thrust_factor();
  const double h0 = opt.start_alt_ft * kFoot_m, h_end = opt.end_alt_ft * kFoot_m;
  // Drawn always, so that switching effects on or off leaves the other draws unchanged.
  const double bank_u = Uniform01(rng_eff);
  if (opt.effects.bank_rad != 0) rec.bank_trigger_alt_m = h0 + (0.15 + 0.40 * bank_u) * (h_end - h0);

  State s;
  Mode mode;
  StartState(opt, sched, model, &s, &mode);
  if (mode.flaps) rec.config_retract_time_s = kNaN;
  IntegrateClimb(opt, model, s, mode, &out);
  ObserveClimb(ac, opt, rng_obs, &out);
  return out;
}

void ObserveTruth(const aircraft::AircraftSpec& ac, SimulatedFlight* out) {
  Rng rng_obs(SubSeed(out->options.seed, 1));  // the draws SimulateClimb's observations take
  out->observed = trajectory::RawTrajectory();
  out->mass_at_obs_kg.clear();
  ObserveClimb(ac, out->options, rng_obs, out);
}

bool WholeFlightOptions::Validate(std::string* why) const {
  if (!(cruise_alt_ft >= 12000 && cruise_alt_ft <= 45000))
    return Fail(why, "WholeFlightOptions: cruise altitude must be within 12,000-45,000 ft");
  if (!(cruise_s >= 0 && cruise_s <= 86400)) return Fail(why, "WholeFlightOptions: cruise must last 0-86,400 s");
  if (!(descent_cas_kt >= 200 && descent_cas_kt <= 360))
    return Fail(why, "WholeFlightOptions: descent CAS must be within 200-360 kt");
  if (!(end_alt_ft >= 1500 && end_alt_ft < cruise_alt_ft - 2000))
    return Fail(why, "WholeFlightOptions: the descent must end at 1,500 ft or above, 2,000 ft below cruise");
  if (!(idle_thrust_level >= 0 && idle_thrust_level <= 5))
    return Fail(why, "WholeFlightOptions: idle thrust level must be within [0, 5]");
  if (!(level_off_rate_fpm >= 0 && level_off_rate_fpm <= 3000))
    return Fail(why, "WholeFlightOptions: the level-off rate must be within [0, 3000] ft/min (0: climb to cruise)");
  return true;
}

std::vector<SimulatedFlight> SimulateFleet(const FleetOptions& opt) {
  const aircraft::AircraftSpec ac = aircraft::AircraftDatabase::Builtin().Find(opt.typecode, opt.engine);
  return SimulateFleet(ac, opt);
}

SimulatedFlight SimulateFleetFlight(const aircraft::AircraftSpec& ac, const FleetOptions& opt, int i) {
  std::string why;
  if (!opt.Validate(&why)) throw std::invalid_argument("SimulateFleet: " + why);
  if (i < 0) throw std::invalid_argument("SimulateFleetFlight: index " + std::to_string(i) + " must be >= 0");
  double m_lo = opt.mass_min_kg, m_hi = opt.mass_max_kg;
  if (std::isnan(m_lo)) DefaultMassRange(ac, &m_lo, &m_hi);
  const uint64_t fs = FlightSeed(opt.seed, i);
  Rng rng(SubSeed(fs, 3));
  SimOptions so = opt.base;
  so.typecode = ac.typecode;
  so.engine = opt.engine;
  so.cd0 = std::isnan(opt.cd0) ? DefaultCd0(ac) : opt.cd0;
  so.oswald_e = std::isnan(opt.oswald_e) ? DefaultOswald(ac) : opt.oswald_e;
  so.seed = fs;
  const double u_mass = Uniform01(rng), u_head = Uniform01(rng);
  so.mass_kg = m_lo + (m_hi - m_lo) * u_mass;
  if (opt.randomise_heading) so.start_heading_deg = 360.0 * u_head;
  if (opt.randomise_schedule) so.schedule = SpeedSchedule::Randomised(fs);
  if (ac.vmo_kt > 0) so.schedule = so.schedule.Capped((ac.vmo_kt - kVmoMargin_kt) * kKnot_mps);
  so.start_epoch_s = opt.base.start_epoch_s + static_cast<double>(i) * opt.flight_spacing_s;
  return opt.whole_flight ? SimulateWholeFlight(ac, so, opt.whole) : SimulateClimb(ac, so);
}

std::vector<SimulatedFlight> SimulateFleet(const aircraft::AircraftSpec& ac, const FleetOptions& opt) {
  std::string why;
  if (!opt.Validate(&why)) throw std::invalid_argument("SimulateFleet: " + why);
  std::vector<SimulatedFlight> flights;
  flights.reserve(static_cast<size_t>(opt.n_flights));
  for (int i = 0; i < opt.n_flights; ++i) flights.push_back(SimulateFleetFlight(ac, opt, i));
  return flights;
}

}  // namespace ste::sim
