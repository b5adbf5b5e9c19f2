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
// default options and named flight1..flightN. cd0: the true clean C_D0 (NaN: the
// type's database value).
inline std::vector<trajectory::FlightSeries> SimulatedFlights(const std::string& typecode, int n, uint64_t seed,
                                                             const sim::Effects& effects = {},
                                                             double cd0 = sim::FleetOptions::kUseDatabase()) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find(typecode);
  sim::FleetOptions fo;
  fo.typecode = typecode;
  fo.n_flights = n;
  fo.seed = seed;
  fo.base.effects = effects;
  fo.cd0 = cd0;
  std::vector<trajectory::FlightSeries> out;
  for (const auto& f : sim::SimulateFleet(ac, fo)) {
    out.push_back(trajectory::Preprocess(f.observed, {}));
    out.back().file = "flight" + std::to_string(out.size());
  }
  return out;
}

// n simulated A320 climbs (seed 3, C_D0 0.022, e 0.9) preprocessed over the
// window [floor_ft, ceiling_ft]: a short window keeps a model small enough for
// dense checks, the whole 3,000-10,000 ft climb lets the masses follow e.
inline std::vector<trajectory::FlightSeries> SimulatedA320Window(int n, double floor_ft, double ceiling_ft) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  sim::FleetOptions fo;
  fo.typecode = "A320";
  fo.n_flights = n;
  fo.seed = 3;
  fo.cd0 = 0.022;
  fo.oswald_e = 0.9;
  std::vector<trajectory::FlightSeries> out;
  for (const auto& f : sim::SimulateFleet(ac, fo)) {
    trajectory::PreprocessOptions po;
    po.climb_floor_ft = floor_ft;
    po.climb_ceiling_ft = ceiling_ft;
    out.push_back(trajectory::Preprocess(f.observed, po));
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
