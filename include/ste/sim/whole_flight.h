// Whole flights for the simulator: SimulateClimb's climb continued to a
// cruise level, a cruise and an idle descent, observed as one ADS-B file,
// so that the whole-flight model (--phases) is tested on flights whose truth
// is known.
//
//   sim::WholeFlightOptions wf;                 // FL280, 20 min cruise, idle descent to 9,000 ft
//   sim::SimulatedFlight f = sim::SimulateWholeFlight(ac, climb_options, wf);
//
// Physics after the climb (all SI, the climb's atmosphere and polar):
//   ceiling  with level_off_rate_fpm, a climb that falls below that rate above 12,000 ft ends
//            there and cruises where it levelled off (options.end_alt_ft says where)
//   cruise   level at the top-of-climb TAS, T = D, for cruise_s
//   descent  idle thrust T = idle_thrust_level x TurbofanThrust::DescentIdle(V, h, dT), first at
//            the cruise Mach until the CAS reaches descent_cas, then at that CAS to end_alt;
//            (T - D) = m (dV/dh dh/dt + g VS / V) solved for the descent rate (dV/dh of the held
//            Mach or CAS), cos(gamma) in the lift by fixed-point iteration; RK4 at the climb's
//            integration step
//   fuel     the climb burns at the fuelburn effect's law (n_engines x ICAO climb-out flow x
//            T / (0.85 n_engines F00), multiplier 1 unless set); cruise and descent at a high-bypass
//            turbofan's TSFC, (0.4 + 0.45 M) sqrt(T / 288.15 K) lbm/(lbf h) (Mattingly, Aircraft Engine
//            Design, eq. 3.55a): the simulator's own fuel model, not the estimator's
//   path     straight on along the climb's last track; no wind, bank or flaps after the climb
//            (those effects are refused with whole flights)
// The truth columns of the cruise and the descent are those of the climb (segment: the climb
// schedule's last); the observation model (lag included) runs over the whole flight.
#pragma once

#include "ste/sim/simulator.h"

namespace ste::sim {

// The truth of a whole flight: where each phase starts.
struct WholeFlightRecord {
  double top_of_climb_s = 0, top_of_descent_s = 0, end_s = 0;  // epoch
  double cruise_alt_m = 0, cruise_mach = 0, descent_cas_mps = 0;
  double mass_top_of_climb_kg = 0, mass_top_of_descent_kg = 0, mass_end_kg = 0;
};

// Simulates one whole flight: the climb of `climb` (its end_alt_ft replaced
// by wf.cruise_alt_ft), then cruise and idle descent. *record, if given, says
// where the phases start. @throw std::invalid_argument on invalid options or
// a climb effect that has no counterpart after the climb (wind, bank, config);
// std::runtime_error when the aircraft cannot fly it (SimulateClimb's).
SimulatedFlight SimulateWholeFlight(const aircraft::AircraftSpec& ac, const SimOptions& climb,
                                    const WholeFlightOptions& wf, WholeFlightRecord* record = nullptr);

}  // namespace ste::sim
