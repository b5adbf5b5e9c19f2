// Thrust model against OpenAP 2.6.2 reference values (data/reference/
// thrust_reference.csv, computed by running openap, see data/README.md).
#include "ste/physics/thrust.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "ste/aircraft/aircraft_db.h"
#include "internal/csv_table.h"
#include "test_util.h"

namespace ste::physics {
namespace {

using test::NearRel;
constexpr double kKt = units::kKnot_mps, kFt = units::kFoot_m, kFpm = units::kFootPerMinute_mps;

TurbofanThrust FromRow(const internal::CsvTable& t, size_t i, ThrustForm form) {
  EngineSpec e;
  e.name = t.Cell(i, "engine");
  e.max_thrust_N = t.Number(i, "F00_N", 0);
  e.bpr = t.Number(i, "bpr", 0);
  e.cruise_thrust_N = t.Number(i, "F_cr_per_engine_N", 0);
  e.cruise_mach = t.Number(i, "cruise_mach", 0);
  // The table prints h_cr in feet rounded to 1e-3 ft; OpenAP holds it in whole metres.
  const double h_cr_m = std::round(t.Number(i, "cruise_alt_ft", 0) * kFt);
  return TurbofanThrust(e, static_cast<int>(t.Number(i, "n_eng", 0)), h_cr_m, e.cruise_mach, form);
}

TEST(Thrust, ExactFormReproducesEveryOpenapReferenceRow) {
  const auto t = internal::ReadCsvTable(test::SourcePath("data/reference/thrust_reference.csv"));
  ASSERT_EQ(t.rows.size(), 180u);
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const auto thrust = FromRow(t, i, ThrustForm::kExact);
    const std::string mode = t.Cell(i, "mode");
    const double v = t.Number(i, "tas_kt", 0) * kKt, h = t.Number(i, "alt_ft", 0) * kFt;
    const double dT = t.Number(i, "dT_K", 0);
    double f = 0;
    if (mode == "climb")
      f = thrust.Climb<OpenapAtmosphere>(v, h, t.Number(i, "roc_fpm", 0) * kFpm, dT);
    else if (mode == "takeoff")
      f = thrust.Takeoff<OpenapAtmosphere>(v, h, dT);
    else if (mode == "descent_idle")
      f = thrust.DescentIdle<OpenapAtmosphere>(v, h, dT);
    else
      FAIL() << "unknown mode " << mode;
    EXPECT_TRUE(NearRel(f, t.Number(i, "F_total_N", 0), 1e-9)) << "line " << t.lines[i] << " " << mode;
  }
}

TEST(Thrust, WorkedExampleA320Climb) {
  // docs/thrust-model.md section 8.
  const auto& db = aircraft::AircraftDatabase::Builtin();
  const auto a320 = db.Find("A320");
  EXPECT_EQ(a320.engine.name, "CFM56-5B4");
  const auto thrust = a320.MakeThrust(ThrustForm::kExact);
  EXPECT_DOUBLE_EQ(thrust.cruise_thrust_per_engine_N(), 22241.0);
  const auto ref = thrust.References<OpenapAtmosphere>(0.0);
  EXPECT_TRUE(NearRel(ref.v_ref_mps, 136.41643, 1e-7));
  EXPECT_NEAR(ref.p_cr_Pa, 22625.7912, 5e-5);  // printed to 4 decimals
  EXPECT_TRUE(NearRel(thrust.Climb<OpenapAtmosphere>(250 * kKt, 5000 * kFt, 2000 * kFpm), 99970.1359, 1e-9));
}

TEST(Thrust, SvobodaFallbackWhenEngineHasNoCruiseThrust) {
  const auto e190 = aircraft::AircraftDatabase::Builtin().Find("E190");
  EXPECT_EQ(e190.engine.cruise_thrust_N, 0.0);
  EXPECT_DOUBLE_EQ(e190.MakeThrust(ThrustForm::kExact).cruise_thrust_per_engine_N(), 0.2 * 77400 + 890);
}

TEST(Thrust, ClimbScalesWithCruiseThrustNotTakeoffThrust) {
  EngineSpec e{"x", 100000.0, 5.0, 20000.0, 0.8, 0.0};
  EngineSpec e2 = e;
  e2.max_thrust_N = 200000.0;  // doubles F00, same F_cr
  TurbofanThrust a(e, 2, 11000, 0.78, ThrustForm::kExact), b(e2, 2, 11000, 0.78, ThrustForm::kExact);
  EXPECT_DOUBLE_EQ(a.Climb(130.0, 2000.0, 10.0), b.Climb(130.0, 2000.0, 10.0));
  e2 = e;
  e2.cruise_thrust_N = 40000.0;  // doubles F_cr
  TurbofanThrust c(e2, 2, 11000, 0.78, ThrustForm::kExact);
  EXPECT_TRUE(NearRel(c.Climb(130.0, 2000.0, 10.0), 2 * a.Climb(130.0, 2000.0, 10.0), 1e-14));
}

TEST(Thrust, SmoothFormEqualsExactAwayFromKinks) {
  const auto b744 = aircraft::AircraftDatabase::Builtin().Find("B744");
  const auto exact = b744.MakeThrust(ThrustForm::kExact), smooth = b744.MakeThrust(ThrustForm::kSmooth);
  for (double h_ft : {3000.0, 6000.0, 8000.0, 12000.0, 20000.0, 27000.0, 33000.0})
    for (double roc : {500.0, 2000.0, -1500.0}) {
      const double v = 250 * kKt, h = h_ft * kFt;
      EXPECT_TRUE(NearRel(smooth.Climb(v, h, roc * kFpm), exact.Climb(v, h, roc * kFpm), 1e-6))
          << h_ft << " ft " << roc << " fpm";
    }
}

TEST(Thrust, SmoothFormBlendsHalfwayAtSegmentBoundaries) {
  const auto a320 = aircraft::AircraftDatabase::Builtin().Find("A320");
  const auto exact = a320.MakeThrust(ThrustForm::kExact), smooth = a320.MakeThrust(ThrustForm::kSmooth);
  const double v = 420 * kKt, roc = 1000 * kFpm;
  const double below = exact.Climb(v, 29999.999 * kFt, roc), above = exact.Climb(v, 30000.001 * kFt, roc);
  EXPECT_GT(above / below, 1.04);  // the documented 4.5 % jump (A320)
  EXPECT_TRUE(NearRel(smooth.Climb(v, 30000.0 * kFt, roc), 0.5 * (below + above), 1e-6));
}

TEST(Thrust, SmoothJetGradientMatchesCentralDifferences) {
  using J = ceres::Jet<double, 3>;
  const auto b744 = aircraft::AircraftDatabase::Builtin().Find("B744");
  const auto smooth = b744.MakeThrust(ThrustForm::kSmooth);
  // Ordinary points and edge points: near 10 000 ft, ROC near 0.
  const double pts[][3] = {{130.0, 1500.0, 10.0}, {150.0, 3048.0, 0.0}, {140.0, 3000.0, 1e-4}, {160.0, 2500.0, -5.0}};
  for (const auto& p : pts) {
    const J f = smooth.Climb(J(p[0], 0), J(p[1], 1), J(p[2], 2));
    for (int k = 0; k < 3; ++k) {
      double lo[3] = {p[0], p[1], p[2]}, hi[3] = {p[0], p[1], p[2]};
      // The ROC step stays inside the 1e-3 ft/min smoothing scale of |ROC| near 0.
      const double eps = k == 2 ? 1e-7 : 1e-4 * std::max(1.0, std::fabs(p[k]));
      lo[k] -= eps;
      hi[k] += eps;
      const double fd = (smooth.Climb(hi[0], hi[1], hi[2]) - smooth.Climb(lo[0], lo[1], lo[2])) / (2 * eps);
      EXPECT_NEAR(f.v[k], fd, 1e-5 * std::max(1.0, std::fabs(fd))) << "point " << p[1] << " arg " << k;
    }
    // The same operations on doubles and on Jets; multiply-add contraction
    // (-march=native) may fuse them differently in each, a few ulps apart.
    const double f_double = smooth.Climb(p[0], p[1], p[2]);
    EXPECT_NEAR(f.a, f_double, 1e-14 * std::fabs(f_double));
  }
}

}  // namespace
}  // namespace ste::physics
