// ISA against published standard-atmosphere values (U.S. Standard Atmosphere
// 1976 / ICAO Doc 7488 tables, geopotential altitude), not against our output.
#include "ste/physics/atmosphere.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace ste::physics {
namespace {

using test::NearRel;

struct IsaRow {
  double h_m, t_K, p_Pa, rho;
};

// Table values, 5-6 significant digits as printed in the tables.
const IsaRow kIsaTable[] = {
    {0.0, 288.15, 101325.0, 1.2250},    {1000.0, 281.65, 89874.6, 1.11164},
    {2000.0, 275.15, 79495.2, 1.00649}, {3000.0, 268.65, 70108.5, 0.909122},
    {5000.0, 255.65, 54019.9, 0.736116}, {8000.0, 236.15, 35599.8, 0.525168},
    {11000.0, 216.65, 22632.1, 0.363918}, {15000.0, 216.65, 12044.6, 0.193674},
    {20000.0, 216.65, 5474.89, 0.0880349},
};

TEST(Isa, MatchesStandardAtmosphereTable) {
  for (const auto& r : kIsaTable) {
    SCOPED_TRACE(r.h_m);
    EXPECT_TRUE(NearRel(IsaAtmosphere::Temperature(r.h_m, 0.0), r.t_K, 1e-9));
    EXPECT_TRUE(NearRel(IsaAtmosphere::Pressure(r.h_m), r.p_Pa, 2e-5));
    EXPECT_TRUE(NearRel(IsaAtmosphere::Density(r.h_m, 0.0), r.rho, 5e-5));
  }
}

TEST(Isa, SpeedOfSoundSeaLevelAndTropopause) {
  EXPECT_TRUE(NearRel(SpeedOfSound(0.0, 0.0), 340.294, 2e-6));
  EXPECT_TRUE(NearRel(SpeedOfSound(11000.0, 0.0), 295.070, 5e-6));
}

TEST(Isa, TemperatureDeviationKeepsPressureAtPressureAltitude) {
  const double h = 3048.0;
  EXPECT_DOUBLE_EQ(IsaAtmosphere::Pressure(h, 15.0), IsaAtmosphere::Pressure(h, 0.0));
  EXPECT_NEAR(IsaAtmosphere::Temperature(h, 15.0) - IsaAtmosphere::Temperature(h, 0.0), 15.0, 1e-12);
  // rho scales with 1/T at fixed p.
  const double ratio = IsaAtmosphere::Density(h, 15.0) / IsaAtmosphere::Density(h, 0.0);
  EXPECT_TRUE(NearRel(ratio, IsaAtmosphere::Temperature(h, 0.0) / IsaAtmosphere::Temperature(h, 15.0), 1e-12));
}

TEST(Isa, PressureContinuousAtTropopause) {
  EXPECT_TRUE(NearRel(IsaAtmosphere::Pressure(10999.999), IsaAtmosphere::Pressure(11000.001), 1e-6));
}

TEST(OpenapIsa, MatchesThrustModelCheckValues) {
  // docs/thrust-model.md section 2 check values (dT = 0).
  // Printed to 4 decimals, so compared to half a unit in the last place.
  EXPECT_NEAR(OpenapAtmosphere::Pressure(0.0, 0.0), 101324.9985, 5e-5);
  EXPECT_NEAR(OpenapAtmosphere::Pressure(3048.0, 0.0), 69676.8348, 5e-5);
  EXPECT_NEAR(OpenapAtmosphere::Pressure(11000.0, 0.0), 22625.7912, 5e-5);
  EXPECT_TRUE(NearRel(SpeedOfSound<OpenapAtmosphere>(0.0, 0.0), 340.293988, 1e-9));
  // The OpenAP quirk: dT shifts sea-level pressure (about 106 600 Pa at +15 K).
  EXPECT_NEAR(OpenapAtmosphere::Pressure(0.0, 15.0), 1.225 * 287.05287 * 303.15, 1e-6);
}

TEST(Airspeed, CasEqualsTasAtSeaLevel) {
  // Exact up to rho0 = 1.225 being p0 / (R T0) rounded (relative 7e-9).
  for (double v : {50.0, 128.6, 250.0}) EXPECT_TRUE(NearRel(TasToCas(v, 0.0, 0.0), v, 1e-8));
}

TEST(Airspeed, KnownCasTasPair) {
  // 250 kt CAS at 10 000 ft ISA is 288.9 kt TAS (E6B / standard tables give 289 kt).
  const double kt = 0.514444;
  const double tas = CasToTas(250.0 * kt, 3048.0, 0.0) / kt;
  EXPECT_NEAR(tas, 288.9, 0.3);
  // A320 worked example of the thrust doc (OpenAP atmosphere): 250 kt TAS at 5000 ft -> 119.74053 m/s CAS.
  EXPECT_TRUE(NearRel(TasToCas<OpenapAtmosphere>(250.0 * kt, 1524.0, 0.0), 119.74053, 1e-7));
}

TEST(Airspeed, CasTasRoundTrip) {
  for (double h : {0.0, 1000.0, 3048.0, 9000.0, 12000.0, 19000.0})
    for (double v : {60.0, 150.0, 240.0})
      for (double dt : {-10.0, 0.0, 15.0}) EXPECT_TRUE(NearRel(CasToTas(TasToCas(v, h, dt), h, dt), v, 1e-12));
}

TEST(Airspeed, MachRoundTrip) {
  EXPECT_TRUE(NearRel(TasToMach(MachToTas(0.78, 10000.0, 5.0), 10000.0, 5.0), 0.78, 1e-14));
}

// The geometric climb rate against the hydrostatic equation integrated numerically
// through the layer an aircraft crosses in one second (dz = -dp / (rho g), rho = p / (R T)),
// in warm, standard and cold air, below and above the tropopause.
TEST(Isa, GeometricClimbRateIntegratesHydrostaticEquation) {
  for (double h : {1000.0, 9000.0, 12000.0})
    for (double dT : {-20.0, 0.0, 15.0}) {
      const double rate = 10.0, tau = IsaAtmosphere::Temperature(h, dT);  // pressure altitude per second
      double z = 0.0;
      const int n = 1000;
      for (int i = 0; i < n; ++i) {  // midpoint rule over pressure altitude h .. h + rate * 1 s
        const double h0 = h + rate * i / n, h1 = h + rate * (i + 1) / n, hm = 0.5 * (h0 + h1);
        const double p0 = IsaAtmosphere::Pressure(h0), p1 = IsaAtmosphere::Pressure(h1);
        const double rho = IsaAtmosphere::Pressure(hm) / (kGasConstantAir * IsaAtmosphere::Temperature(hm, dT));
        z += (p0 - p1) / (rho * kG0_mps2);
      }
      EXPECT_TRUE(NearRel(GeometricClimbRate(rate, tau, h), z, 1e-4)) << h << " m, dT " << dT;
    }
  EXPECT_DOUBLE_EQ(GeometricClimbRate(7.0, IsaAtmosphere::StandardTemperature(3000.0), 3000.0), 7.0);
}

TEST(Isa, JetInstantiationMatchesDoubleAndDerivative) {
  using J = ceres::Jet<double, 1>;
  for (double h : {500.0, 3048.0, 10500.0, 12000.0}) {
    const J hj(h, 0);
    const J rho = IsaAtmosphere::Density(hj, 2.0);
    // Jet and double values, a few ulps apart at most (multiply-add contraction).
    EXPECT_NEAR(rho.a, IsaAtmosphere::Density(h, 2.0), 1e-14 * IsaAtmosphere::Density(h, 2.0));
    const double eps = 1e-3;
    const double fd = (IsaAtmosphere::Density(h + eps, 2.0) - IsaAtmosphere::Density(h - eps, 2.0)) / (2 * eps);
    EXPECT_TRUE(NearRel(rho.v[0], fd, 1e-6));
  }
}

}  // namespace
}  // namespace ste::physics
