// What ste_sim does, as one library call: simulate the flights of one type
// from a known drag polar (sim::SimulateFleetFlight), with the effects of
// `effect_specs` (sim::ParseEffect), and write DIR/<TYPE>_sim<seed>_<i>.csv,
// DIR/manifest.csv and DIR/truth.json whole or not at all. Everything is
// validated and simulated before the disk is touched.
//
//   services::SimRun run;
//   run.type = "B744";
//   run.fo.n_flights = 10;
//   run.out_dir = "sim/";
//   const int code = services::RunSim(run, std::cout, std::cerr);
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/services/run_failure.h"
#include "ste/sim/simulator.h"

namespace ste::services {

struct SimRun {
  sim::FleetOptions fo;  // its typecode, polar and engine are set from the fields below
  std::string type;      // ICAO type designator (required)
  std::string engine_s = aircraft::ToString(sim::FleetOptions().engine);  // "default" or "max-thrust"
  std::string out_dir;
  std::string mass_range_s;  // "MIN,MAX" in kg; "" the type's default range
  std::string aircraft_file, engines_file;  // tables laid over the built-in ones ("" none)
  double cd0 = sim::FleetOptions::kUseDatabase();  // NaN: the type's published C_D0
  double e = sim::OswaldInsideFitPrior();
  bool e_given = false;  // e was chosen (truth.json says where it came from)
  bool no_quantise = false, no_noise = false, fixed_schedule = false, force = false, quiet = false;
  std::vector<std::string> effect_specs;  // "name=value[,key=value...]" each
  // Filled when a bad --aircraft or --engines table stops the run, with its
  // file, line and column (other failures: the message on `err` and the code).
  RunFailure* failure = nullptr;
};

// Runs `run`: notes and errors to `err` (each line "ste_sim: ..."), the
// summary line to `out`. @return the exit code of docs/ste_sim.md (0, 64, 65,
// 66, 70, 71, 73, 78).
int RunSim(const SimRun& run, std::ostream& out, std::ostream& err);

}  // namespace ste::services
