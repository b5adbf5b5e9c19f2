#include "ste/sim/whole_flight.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "ste/physics/atmosphere.h"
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
using units::kKnot_mps;

constexpr double kEarthRadius_m = kFlatEarthRadius_m;
// Thrust-specific fuel consumption of a high-bypass turbofan, (0.4 + 0.45 M) sqrt(theta) lbm/(lbf h)
// (Mattingly, Aircraft Engine Design, 2nd ed., eq. 3.55a), theta = T / 288.15 K; 1 lbm/(lbf h) = 28.33 mg/(N s).
constexpr double kLbPerLbfHour_kg_per_Ns = 0.45359237 / (4.4482216152605 * 3600.0);

// The flight after its climb: the aircraft, the day, and one step's physics.
class AfterClimb {
 public:
  AfterClimb(const aircraft::AircraftSpec& ac, const SimOptions& opt)
      : ac_(ac), thrust_(ac.MakeThrust(physics::ThrustForm::kExact)), cd0_(opt.cd0),
        k_(physics::InducedDragFactor(opt.oswald_e, ac.aspect_ratio)),
        dT_(opt.dT_K + opt.effects.temperature_dT_K) {}

  // One evaluated point of the cruise (level, T = D) or the descent (idle).
  struct Point {
    double v = 0, hdot = 0, vs = 0, accel = 0, gamma = 0, thrust = 0, drag = 0, cl = 0, cd = 0, flow = 0;
    double temp = 0, rho = 0;
  };

  double dT() const { return dT_; }
  double Temperature(double h) const { return IsaAtmosphere::Temperature(h, dT_); }
  double TasOfMach(double mach, double h) const { return mach * physics::SpeedOfSoundFromTemperature(Temperature(h)); }
  double TasOfCas(double cas, double h) const { return physics::CasToTas<IsaAtmosphere>(cas, h, dT_); }
  double CasOf(double v, double h) const { return physics::TasToCas<IsaAtmosphere>(v, h, dT_); }

  Point Level(double h, double v, double m) const {
    Point p = Air(h, v);
    p.cl = m * kG0_mps2 / QS(p, v);
    p.cd = cd0_ + k_ * p.cl * p.cl;
    p.drag = p.thrust = QS(p, v) * p.cd;
    p.flow = Flow(p.thrust, v / physics::SpeedOfSoundFromTemperature(p.temp), p.temp);
    return p;
  }

  // The idle descent at speed v(h) (dv_dh its slope along the held Mach or CAS).
  Point Idle(double h, double v, double dv_dh, double m, double level) const {
    Point p = Air(h, v);
    const double qs = QS(p, v), ratio = p.temp / IsaAtmosphere::Temperature(h, 0.0);  // dz/dh
    p.thrust = level * thrust_.DescentIdle(v, h, dT_);
    double sin_g = 0.0;
    for (int it = 0; it < 50; ++it) {  // cos(gamma) in the lift: fixed point in the path angle
      p.cl = m * kG0_mps2 * std::sqrt(1.0 - sin_g * sin_g) / qs;
      p.cd = cd0_ + k_ * p.cl * p.cl;
      p.drag = qs * p.cd;
      p.hdot = (p.thrust - p.drag) / (m * (dv_dh + kG0_mps2 * ratio / v));
      const double next = p.hdot * ratio / v;
      if (std::fabs(next - sin_g) < 1e-13) break;
      sin_g = next;
    }
    p.vs = p.hdot * ratio;
    p.gamma = std::asin(p.vs / v);
    p.accel = dv_dh * p.hdot;
    p.flow = Flow(p.thrust, v / physics::SpeedOfSoundFromTemperature(p.temp), p.temp);
    return p;
  }

 private:
  Point Air(double h, double v) const {
    Point p;
    p.v = v;
    p.temp = Temperature(h);
    p.rho = IsaAtmosphere::Density(h, dT_);
    return p;
  }
  double QS(const Point& p, double v) const { return 0.5 * p.rho * v * v * ac_.wing_area_m2; }
  // Fuel flow at thrust T and the point's Mach and temperature (Mattingly's law above).
  static double Flow(double thrust, double mach, double temp_K) {
    return (0.4 + 0.45 * mach) * std::sqrt(temp_K / 288.15) * kLbPerLbfHour_kg_per_Ns * thrust;
  }

  const aircraft::AircraftSpec& ac_;
  physics::TurbofanThrust thrust_;
  double cd0_, k_, dT_;
};

// Appends one point to every truth column; position straight on along the last track.
void Push(TruthSeries* tr, double dt, double h, double m, const AfterClimb& air, const AfterClimb::Point& p,
          double lat0_deg) {
  const double track = tr->track_rad.back();
  const double gs = p.v * std::cos(p.gamma);
  const double lat = tr->latitude_deg.back() + gs * std::cos(track) * dt / kEarthRadius_m / kDeg_rad;
  const double lon = tr->longitude_deg.back() +
                     gs * std::sin(track) * dt / (kEarthRadius_m * std::cos(lat0_deg * kDeg_rad)) / kDeg_rad;
  tr->time_s.push_back(tr->time_s.back() + dt);
  tr->altitude_m.push_back(h);
  tr->height_m.push_back(tr->height_m.back() + p.vs * dt);
  tr->tas_mps.push_back(p.v);
  tr->cas_mps.push_back(air.CasOf(p.v, h));
  tr->mach.push_back(p.v / physics::SpeedOfSoundFromTemperature(p.temp));
  tr->vs_mps.push_back(p.vs);
  tr->hdot_mps.push_back(p.hdot);
  tr->accel_mps2.push_back(p.accel);
  tr->wind_accel_mps2.push_back(0.0);
  tr->gamma_rad.push_back(p.gamma);
  tr->mass_kg.push_back(m);
  tr->fuel_flow_kg_s.push_back(p.flow);
  tr->thrust_N.push_back(p.thrust);
  tr->thrust_max_N.push_back(p.thrust);
  tr->drag_N.push_back(p.drag);
  tr->cl.push_back(p.cl);
  tr->cd.push_back(p.cd);
  tr->cd0.push_back(tr->cd0.back());
  tr->k.push_back(tr->k.back());
  tr->load_factor.push_back(1.0);
  tr->bank_rad.push_back(0.0);
  tr->heading_rad.push_back(tr->heading_rad.back());
  tr->track_rad.push_back(track);
  tr->groundspeed_mps.push_back(gs);
  tr->wind_along_mps.push_back(0.0);
  tr->wind_cross_mps.push_back(0.0);
  tr->temperature_K.push_back(p.temp);
  tr->density_kgpm3.push_back(p.rho);
  tr->latitude_deg.push_back(lat);
  tr->longitude_deg.push_back(lon);
  tr->segment.push_back(tr->segment.back());
}

}  // namespace

SimulatedFlight SimulateWholeFlight(const aircraft::AircraftSpec& ac, const SimOptions& climb,
                                    const WholeFlightOptions& wf, WholeFlightRecord* record) {
  std::string why;
  if (!wf.Validate(&why)) throw std::invalid_argument("SimulateWholeFlight: " + why);
  const Effects& e = climb.effects;
  if (e.wind_ref_mps != 0 || e.bank_rad != 0 || e.config_dcd0 != 0)
    throw std::invalid_argument("SimulateWholeFlight: wind, bank and config have no counterpart after the climb; "
                                "simulate them on climbs");
  SimOptions c = climb;
  c.end_alt_ft = wf.cruise_alt_ft;
  if (wf.level_off_rate_fpm > 0) c.level_off_roc_fpm = wf.level_off_rate_fpm;
  // A whole flight burns fuel throughout: the climb at the fuelburn effect's ICAO law (multiplier 1
  // unless one was asked for), cruise and descent at a high-bypass turbofan's TSFC.
  if (c.effects.fuelburn == 0.0 && ac.engine.fuel_flow_climb_kg_s > 0) c.effects.fuelburn = 1.0;
  SimulatedFlight f;
  try {
    f = SimulateClimb(ac, c);
  } catch (const std::runtime_error& err) {
    // The climb's own message says where it stalled; a whole flight has a way out it does not.
    if (c.level_off_roc_fpm > 0) throw;
    throw std::runtime_error(std::string(err.what()) +
                             "; a flight too heavy for its cruise altitude levels off with --level-off-rate 300 "
                             "(WholeFlightOptions::level_off_rate_fpm)");
  }
  TruthSeries& tr = f.truth;
  const AfterClimb air(ac, f.options);
  const double dt = f.options.integration_dt_s, lat0 = f.options.start_lat_deg;
  WholeFlightRecord rec;
  rec.top_of_climb_s = tr.time_s.back();
  rec.mass_top_of_climb_kg = tr.mass_kg.back();
  // Cruise: level at the top-of-climb TAS; the mass by RK4 (the flow depends on it through the drag).
  const double h_cr = tr.altitude_m.back(), v_cr = tr.tas_mps.back();
  rec.cruise_alt_m = h_cr;
  rec.cruise_mach = tr.mach.back();
  double m = tr.mass_kg.back();
  const long cruise_steps = std::lround(wf.cruise_s / dt);
  for (long i = 0; i < cruise_steps; ++i) {
    auto rate = [&](double mm) { return -air.Level(h_cr, v_cr, mm).flow; };
    const double k1 = rate(m), k2 = rate(m + 0.5 * dt * k1), k3 = rate(m + 0.5 * dt * k2), k4 = rate(m + dt * k3);
    m += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    Push(&tr, dt, h_cr, m, air, air.Level(h_cr, v_cr, m), lat0);
  }
  rec.top_of_descent_s = tr.time_s.back();
  rec.mass_top_of_descent_kg = m;
  // Idle descent: the cruise Mach until the CAS reaches descent_cas, then that CAS.
  const double cas_d = wf.descent_cas_kt * kKnot_mps, h_end = wf.end_alt_ft * kFoot_m;
  bool mach_hold = air.CasOf(v_cr, h_cr) < cas_d;
  double cas_held = cas_d, h = h_cr;
  auto speed = [&](double hh, double* dv_dh) {
    auto v_at = [&](double x) { return mach_hold ? air.TasOfMach(rec.cruise_mach, x) : air.TasOfCas(cas_held, x); };
    *dv_dh = (v_at(hh + 1.0) - v_at(hh - 1.0)) / 2.0;
    return v_at(hh);
  };
  auto point = [&](double hh, double mm) {
    double dv_dh;
    const double v = speed(hh, &dv_dh);
    return air.Idle(hh, v, dv_dh, mm, wf.idle_thrust_level);
  };
  const double max_s = 3.0 * 3600.0;
  for (double t = 0; h > h_end; t += dt) {
    if (t > max_s) throw std::runtime_error("SimulateWholeFlight: the idle descent did not reach its end in 3 h");
    if (mach_hold && air.CasOf(air.TasOfMach(rec.cruise_mach, h), h) >= cas_d) {
      mach_hold = false;
      cas_held = air.CasOf(air.TasOfMach(rec.cruise_mach, h), h);  // continuous in speed
    }
    const AfterClimb::Point p1 = point(h, m);
    const AfterClimb::Point p2 = point(h + 0.5 * dt * p1.hdot, m - 0.5 * dt * p1.flow);
    const AfterClimb::Point p3 = point(h + 0.5 * dt * p2.hdot, m - 0.5 * dt * p2.flow);
    const AfterClimb::Point p4 = point(h + dt * p3.hdot, m - dt * p3.flow);
    if (!(p1.hdot < 0)) throw std::runtime_error("SimulateWholeFlight: idle thrust exceeds the drag at " +
                                                 std::to_string(static_cast<int>(h / kFoot_m)) + " ft");
    h += dt / 6.0 * (p1.hdot + 2 * p2.hdot + 2 * p3.hdot + p4.hdot);
    m -= dt / 6.0 * (p1.flow + 2 * p2.flow + 2 * p3.flow + p4.flow);
    Push(&tr, dt, h, m, air, point(h, m), lat0);
  }
  rec.descent_cas_mps = cas_held;
  rec.end_s = tr.time_s.back();
  rec.mass_end_kg = m;
  f.effects.fuel_burnt_kg = tr.mass_kg.front() - tr.mass_kg.back();
  ObserveTruth(ac, &f);
  if (record) *record = rec;
  return f;
}

}  // namespace ste::sim
