// Shared test helper: simulated A320-like climb sets, preprocessed as ste_fit
// would, for the tests of the diagnosis that need flight sets with a known
// unmodelled effect.
#pragma once

#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/model_options.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace ste::test {

// n climbs of `typecode` (seeded) with the given effects, preprocessed with the
// default options and named flight1..flightN.
inline std::vector<trajectory::FlightSeries> SimulatedFlights(const std::string& typecode, int n, uint64_t seed,
                                                             const sim::Effects& effects = {}) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find(typecode);
  sim::FleetOptions fo;
  fo.typecode = typecode;
  fo.n_flights = n;
  fo.seed = seed;
  fo.base.effects = effects;
  std::vector<trajectory::FlightSeries> out;
  for (const auto& f : sim::SimulateFleet(ac, fo)) {
    out.push_back(trajectory::Preprocess(f.observed, {}));
    out.back().file = "flight" + std::to_string(out.size());
  }
  return out;
}

// Flaps extended below the simulator's retraction altitude with this C_D0 increment.
inline sim::Effects Flaps(double dcd0) {
  sim::Effects e;
  e.config_dcd0 = dcd0;
  return e;
}

// The base model for simulated flights, which keep their mass (no fuel burn).
inline model::ModelOptions ConstantMassModel() {
  model::ModelOptions m;
  m.fuel_burn = false;
  return m;
}

}  // namespace ste::test
