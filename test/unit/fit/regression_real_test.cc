// Regression on the bundled real flights (data/examples, data/recorder): MAP results against
// stored values (test/data/regression_map.csv). The stored values are this
// engine's own output, kept to detect unintended changes; the tolerance (2 %
// of the value, 5e-4 absolute on C_D0, 0.01 on e) covers the solver's
// termination tolerances and floating-point differences across compilers, and
// nothing more. Independent checks: the recorder (QAR) flight's fitted mass
// against its recorded mass, and physical plausibility of every fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ste/fit/pipeline.h"
#include "ste/fit/posterior.h"
#include "internal/csv_table.h"
#include "test_util.h"

namespace ste::fit {
namespace {

// thrust: the uncalibrated model (f = 1) by default, which the stored values
// and the recorder's mass check are about; the calibrated default is checked
// on its own below.
TypeFit FitFile(const std::string& file, const std::string& model, bool use_recorded_mass = true,
                FitRequest::ThrustSource thrust = FitRequest::ThrustSource::kNone) {
  FitRequest req;
  req.thrust_source = thrust;
  req.model.use_recorded_mass = use_recorded_mass;
  req.inputs = {test::SourcePath("data/" + file)};
  model::ModelKind kind;
  model::FromString(model, &kind);
  req.model.SetKind(kind);
  const LoadResult loaded = LoadFlights(req);
  EXPECT_TRUE(loaded.flights.at(0).usable) << loaded.flights[0].error;
  return FitType(loaded, GroupByType(loaded).at(0), req);
}

TEST(RegressionReal, MapMatchesStoredValues) {
  const auto t = internal::ReadCsvTable(test::SourcePath("test/data/regression_map.csv"));
  ASSERT_GE(t.rows.size(), 12u);
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::string file = t.Cell(i, "file"), model = t.Cell(i, "model");
    SCOPED_TRACE(file + " " + model);
    const TypeFit f = FitFile(file, model);
    EXPECT_TRUE(f.map.converged);
    const double cd0 = t.Number(i, "cd0", NAN), e = t.Number(i, "e", NAN), mass = t.Number(i, "mass_kg", NAN);
    EXPECT_NEAR(f.map.cd0, cd0, std::max(5e-4, 0.02 * cd0));
    EXPECT_NEAR(f.map.e, e, 0.01);
    EXPECT_NEAR(f.map.flight_mass_kg[0], mass, 0.02 * mass);
    // Plausibility: masses inside [OEW, MTOW], C_D0 non-negative and below 0.1.
    EXPECT_GE(f.map.flight_mass_kg[0], f.aircraft.oew_kg);
    EXPECT_LE(f.map.flight_mass_kg[0], f.aircraft.mtow_kg);
    EXPECT_GE(f.map.cd0, 0.0);
    EXPECT_LT(f.map.cd0, 0.1);
  }
}

TEST(RegressionReal, RecorderFlightMassMatchesRecordedMass) {
  // The A320 flight-recorder climb: recorded gross weight 69,509 -> 69,236 kg in
  // the window. Fitted with its TAS column by the kinematic model, without the
  // recorded mass as an observation, the mass must lie within 2 Laplace sd of
  // the recorded mean: an estimate from the kinematics alone.
  const TypeFit f = FitFile("recorder/A320_qar2023_climb.csv", "kinematic", /*use_recorded_mass=*/false);
  const auto& series = f.model.flights[0];
  ASSERT_FALSE(series.mass_obs_kg.empty());
  double recorded = 0;
  int n = 0;
  for (double m : series.mass_obs_kg)
    if (std::isfinite(m)) recorded += m, ++n;
  recorded /= n;
  EXPECT_NEAR(recorded, 69380, 200);  // independent: the file's own column
  EXPECT_EQ(series.airspeed_source, trajectory::AirspeedSource::kTas);
  const double sd = f.map.laplace.flight_mass_sd_kg[0];
  EXPECT_NEAR(f.map.flight_mass_kg[0], recorded, 2 * sd) << "sd " << sd;
}

// The calibrated thrust level (data/thrust_calibration.csv, the default) on
// the recorder climb with its TAS and recorded mass: the C_D0 of a clean A320
// lies in [0.018, 0.028] (the paper's Table VIII and OpenAP: 0.018-0.024),
// where the uncalibrated model gives about 0.007. Independent of the stored
// values: the calibration comes from the flight's fuel flow, not from a fit.
TEST(RegressionReal, CalibratedThrustGivesAPlausibleRecorderPolar) {
  const TypeFit f = FitFile("recorder/A320_qar2023_climb.csv", "kinematic", true,
                            FitRequest::ThrustSource::kCalibration);
  EXPECT_TRUE(f.map.converged);
  EXPECT_EQ(f.thrust.source, FitRequest::ThrustSource::kCalibration);
  EXPECT_TRUE(f.thrust.engine_matched);
  EXPECT_GT(f.map.thrust_factor, 1.0);
  EXPECT_GE(f.map.cd0, 0.018);
  EXPECT_LE(f.map.cd0, 0.028);
  // The fitted mass within 2 % of the recorded one: with the flap-retraction points in the
  // window (--max-clean-cl 0) the level pulled it 3.8 % above, 7 sd of its observation.
  const double m_rec = model::RecordedStartMass(f.model, 0);
  const double m_fit = f.map.x[f.model.program.block(f.model.layout[0].mass_block).offset];
  EXPECT_NEAR(m_fit, m_rec, 0.02 * m_rec);
}

// A C_D0 below the lowest published clean value (0.012, the paper's Table VIII)
// with an uncalibrated thrust level gets a warning naming that cause and the
// engine; a calibrated engine's fit does not.
TEST(RegressionReal, LowCd0WithAnUncalibratedThrustLevelIsNamed) {
  const TypeFit b744 = FitFile("examples/B744_7c4779_202007220528_climb.csv", "kinematic", true,
                               FitRequest::ThrustSource::kCalibration);
  ASSERT_LT(b744.map.cd0, 0.012);
  ASSERT_FALSE(b744.thrust.engine_matched);
  int named = 0;
  for (const auto& w : MapWarnings(b744, nullptr))
    named += w.code == FindingCode::kLowCd0UncalibratedThrust &&
             w.message.find("lowest published clean C_D0") != std::string::npos &&
             w.message.find(b744.aircraft.engine.name) != std::string::npos;
  EXPECT_EQ(named, 1);
  const auto caveats = PolarCaveats(b744, nullptr);
  EXPECT_NE(std::find(caveats.begin(), caveats.end(), "C_D0 low: thrust level not calibrated"), caveats.end());
  const TypeFit a320 = FitFile("recorder/A320_qar2023_climb.csv", "kinematic", true,
                               FitRequest::ThrustSource::kCalibration);
  EXPECT_FALSE(Contains(MapWarnings(a320, nullptr), FindingCode::kLowCd0UncalibratedThrust));
}

// The bundled example (scripts/run_example.sh) with ste_fit's sampler defaults:
// 4 x (500 + 2,000), split HMC, the default seed. Its posterior piles C_D0
// against 0; under an exp transform of C_D0 that tail gave 4 divergences in
// 8,000 draws. Clean diagnostics are the example's promise.
TEST(RegressionReal, BundledExamplePosteriorHasCleanDiagnostics) {
  const TypeFit f = FitFile("examples/B744_7c4779_202007220528_climb.csv", "kinematic", true,
                            FitRequest::ThrustSource::kCalibration);
  mcmc::SamplerOptions o;
  o.integrator = mcmc::SamplerOptions::kGaussianSplit;
  const Posterior p = SamplePosterior(f.model, f.map, o, nullptr, nullptr);
  int divergences = 0, saturated = 0;
  for (const ChainDiagnostics& c : p.chains) divergences += c.divergences, saturated += c.max_depth_hits;
  EXPECT_EQ(divergences, 0);
  EXPECT_EQ(saturated, 0);
  for (const auto* s : {&p.cd0, &p.e, &p.k, &p.flight_mass.at(0)}) {
    EXPECT_LT(s->rhat, 1.01) << s->name;
    EXPECT_GT(s->ess_bulk, 400) << s->name;
    EXPECT_GT(s->ess_tail, 400) << s->name;
  }
  // Piled against 0, as the README describes: the 5 % quantile below 0.001 and the mean within
  // two posterior sd of 0.
  EXPECT_LT(p.cd0.q05, 0.001);
  EXPECT_LT(p.cd0.mean, 2 * p.cd0.sd);
  EXPECT_EQ(p.cd0_transform, model::Cd0Transform::kSoftplus);  // MAP 0.0103 +- 0.0064: within 3 sd of 0
}

TEST(Cd0TransformFor, SoftplusOnlyWithinThreeSdOfZero) {
  const TypeFit f = FitFile("examples/B744_7c4779_202007220528_climb.csv", "kinematic");
  MapResult map = f.map;
  map.cd0 = 0.025, map.laplace.cd0_sd = 0.0012;  // the simulated 304-step climb
  EXPECT_EQ(Cd0TransformFor(f.model, map), model::Cd0Transform::kLog);
  map.cd0 = 0.0035;  // 2.9 sd
  EXPECT_EQ(Cd0TransformFor(f.model, map), model::Cd0Transform::kSoftplus);
  map.cd0 = 0.0037;  // 3.1 sd
  EXPECT_EQ(Cd0TransformFor(f.model, map), model::Cd0Transform::kLog);
  map.cd0 = 0.025, map.laplace.cd0_sd = NAN;  // no Laplace sd: the safe side
  EXPECT_EQ(Cd0TransformFor(f.model, map), model::Cd0Transform::kSoftplus);
  map.cd0 = 1e-6, map.laplace.cd0_sd = 1e-8;  // on its bound, below 1 % of the prior mean
  EXPECT_EQ(Cd0TransformFor(f.model, map), model::Cd0Transform::kSoftplus);
}

}  // namespace
}  // namespace ste::fit

namespace ste::fit {
namespace {

// With its mass column used (the default), the recorder climb's fitted mass is
// held to the recorded one within the stated sd, and a Laplace sd that cannot
// exceed it; without it, the mass is free and its sd is much larger.
TEST(RegressionReal, RecordedMassAnchorsTheFlightMass) {
  const TypeFit used = FitFile("recorder/A320_qar2023_climb.csv", "kinematic");
  const TypeFit free = FitFile("recorder/A320_qar2023_climb.csv", "kinematic", false);
  const double m_rec = model::RecordedStartMass(used.model, 0);
  ASSERT_TRUE(std::isfinite(m_rec));
  // The recorded window mean (69,380 kg) carried back by under a tonne of climb fuel.
  EXPECT_GT(m_rec, 69380.0);
  EXPECT_LT(m_rec, 69380.0 + 1000.0);
  const double sd_obs = used.model.options.recorded_mass_rel_sd * m_rec;
  const double m_fit = used.map.x[used.model.program.block(used.model.layout[0].mass_block).offset];
  EXPECT_NEAR(m_fit, m_rec, 2 * sd_obs);
  EXPECT_LE(used.map.laplace.flight_mass_sd_kg[0], sd_obs * 1.0001);
  EXPECT_GT(free.map.laplace.flight_mass_sd_kg[0], 2 * sd_obs);
  EXPECT_TRUE(used.map.converged);
}

}  // namespace
}  // namespace ste::fit
