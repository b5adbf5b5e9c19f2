// The wind check on simulated flights with a known along-track wind and a TAS
// column: the measured wind (groundspeed - TAS) is the simulated one; the wind
// fitted on the groundspeed-only view agrees with it within 3 of the fit's own
// Laplace sd (from the prior and the observation noise), and when that sd is
// close to the prior's (ADS-B alone hardly informs the wind) the check says
// the wind is not identified; bad inputs are refused.
#include "ste/gap/wind_check.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"
#include "ste/units.h"
#include "sim_util.h"

namespace ste::gap {
namespace {

struct Views {
  std::vector<trajectory::FlightSeries> with_tas, groundspeed;
  std::vector<sim::TruthSeries> truth;
};

// Four A320 climbs with a tailwind of `wind_kt` at 10,000 ft (linear in
// altitude), ADS-B observations plus a TAS column.
Views Simulate(double wind_kt, uint64_t seed) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  sim::FleetOptions fo;
  fo.typecode = "A320";
  fo.n_flights = 4;
  fo.seed = seed;
  fo.base.obs.tas = true;
  fo.base.effects.wind_ref_mps = wind_kt * units::kKnot_mps;
  fo.base.effects.wind_shear_inertia = false;  // the model's wind term has no shear inertia
  Views v;
  trajectory::PreprocessOptions no_tas;
  no_tas.use_tas_column = false;
  for (const auto& f : sim::SimulateFleet(ac, fo)) {
    v.with_tas.push_back(trajectory::Preprocess(f.observed, {}));
    v.groundspeed.push_back(trajectory::Preprocess(f.observed, no_tas));
    v.with_tas.back().file = v.groundspeed.back().file = "flight" + std::to_string(v.with_tas.size());
    v.truth.push_back(f.truth);
  }
  return v;
}

// The simulated along-track wind averaged over the preprocessed grid of f.
double TrueMeanWind(const sim::TruthSeries& truth, const trajectory::FlightSeries& f) {
  double sum = 0;
  size_t j = 0;
  for (size_t t = 0; t < f.size(); ++t) {
    const double epoch = f.t0_epoch_s + f.time_s[t];
    while (j + 1 < truth.size() && truth.time_s[j + 1] <= epoch) ++j;
    sum += truth.wind_along_mps[j];
  }
  return sum / f.size();
}

TEST(WindCheck, MeasuredWindIsTheSimulatedOneAndTheFitIsWithinItsSd) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const Views v = Simulate(30.0, 31);
  // The flight checked has TAS; the others are seen as ADS-B alone.
  std::vector<trajectory::FlightSeries> flights = v.groundspeed;
  flights[0] = v.with_tas[0];
  ASSERT_EQ(flights[0].airspeed_source, trajectory::AirspeedSource::kTas);
  const WindCheck c = CheckWind(ac, flights, 0, v.groundspeed[0], test::ConstantMassModel());
  EXPECT_GT(c.steps, 100);
  // Measured: the simulated wind, 30 kt at 10,000 ft linear through 0 at sea level (1 kt
  // quantisation of groundspeed and TAS averages out; sqrt(gs^2 + vs^2) - TAS differs from the
  // horizontal wind by w (1 - cos gamma), a few cm/s).
  const double truth = TrueMeanWind(v.truth[0], v.with_tas[0]);
  EXPECT_GT(truth, 7.0);
  EXPECT_NEAR(c.measured_mean_mps, truth, 0.5);
  // The fit against the measurement, within 3 of its own Laplace sd.
  ASSERT_TRUE(std::isfinite(c.fitted_mean_sd_mps));
  EXPECT_GT(c.fitted_mean_sd_mps, 0.0);
  EXPECT_LT(std::fabs(c.mean_diff_mps), 3.0 * c.fitted_mean_sd_mps)
      << "fitted " << c.fitted_mean_mps << " +- " << c.fitted_mean_sd_mps << ", measured " << c.measured_mean_mps;
  // RMS difference >= |mean difference| (the RMS includes the spread).
  EXPECT_GE(c.rms_diff_mps + 1e-12, std::fabs(c.mean_diff_mps));
  // Identification said as it is.
  const bool uninformed = c.fitted_mean_sd_mps > 0.5 * c.prior_sd_mps;
  EXPECT_EQ(c.note.find("not identified") != std::string::npos, uninformed) << c.note;
}

TEST(WindCheck, NoWindIsMeasuredAsNone) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const Views v = Simulate(0.0, 33);
  const WindCheck c = CheckWind(ac, v.with_tas, 1, v.groundspeed[1], test::ConstantMassModel());
  EXPECT_NEAR(c.measured_mean_mps, 0.0, 0.5);
  EXPECT_LT(c.measured_sd_mps, 1.0);  // 1 kt quantisation of two speeds
  EXPECT_LT(std::fabs(c.mean_diff_mps), 3.0 * c.fitted_mean_sd_mps);
}

TEST(WindCheck, RefusesAFlightWithoutTas) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const Views v = Simulate(0.0, 32);
  EXPECT_THROW(CheckWind(ac, v.groundspeed, 0, v.groundspeed[0], test::ConstantMassModel()), std::invalid_argument);
  EXPECT_THROW(CheckWind(ac, v.with_tas, 0, v.with_tas[0], test::ConstantMassModel()), std::invalid_argument);  // the view has TAS
  EXPECT_THROW(CheckWind(ac, v.with_tas, 7, v.groundspeed[0], test::ConstantMassModel()), std::invalid_argument);
}

}  // namespace
}  // namespace ste::gap
