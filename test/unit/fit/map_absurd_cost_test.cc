// A MAP point whose final cost is not finite, or absurd for the number of residuals, is never
// called converged, whatever the solver's termination: such a "fit" sits where nothing fits
// (typically at the prior of impossible data) and must not be reported as an estimate.
#include <gtest/gtest.h>

#include <cmath>

#include "ste/fit/map_fit.h"
#include "ste/fit/pipeline.h"
#include "test_util.h"

namespace ste::fit {
namespace {

trajectory::FlightSeries BundledClimb() {
  FitRequest req;
  req.inputs = {test::SourcePath("data/examples/A319_3944e4_202110071409_climb.csv")};
  const LoadResult loaded = LoadFlights(req);
  EXPECT_TRUE(loaded.flights.at(0).usable) << loaded.flights.at(0).error;
  return loaded.flights.at(0).series;
}

TEST(MapAbsurdCost, ValidClimbConverges) {
  model::SteModel m = model::BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A319"), {BundledClimb()}, {});
  const MapResult r = FitMap(m, {});
  EXPECT_TRUE(r.converged) << r.termination;
  EXPECT_TRUE(std::isfinite(r.cost));
}

TEST(MapAbsurdCost, ObservationsNothingCanFitAreNotConverged) {
  // Observed vertical rates a million times the smoothed ones, past the data boundary's guard:
  // the observation terms cannot be fitted by any trajectory the dynamics allow.
  trajectory::FlightSeries s = BundledClimb();
  for (double& v : s.vs_obs_mps) v *= 1e6;
  model::SteModel m = model::BuildSteModel(aircraft::AircraftDatabase::Builtin().Find("A319"), {s}, {});
  MapOptions o;
  o.global_start = GlobalStart::kNever;
  o.compute_covariance = false;
  const MapResult r = FitMap(m, o);
  EXPECT_FALSE(r.converged) << "cost " << r.cost << ", " << r.termination;
  EXPECT_TRUE(Contains(r.warnings, FindingCode::kCostAbsurd));
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.message.find("not finite or absurd") != std::string::npos;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace ste::fit
