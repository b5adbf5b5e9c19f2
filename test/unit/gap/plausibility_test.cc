// Physical bounds of the effects' fitted parameters: a fit outside them is named
// implausible (by its per-flight extremes where there are several flights), a fit
// inside them is not, and every effect size the blind study simulates lies inside.
#include "ste/gap/plausibility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>


namespace ste::gap {
namespace {

FitSummary With(const std::string& name, double v) {
  FitSummary f;
  f.parameters[name] = v;
  return f;
}

TEST(Plausibility, AFitWithoutEffectParametersIsPlausible) { EXPECT_EQ(Implausible(FitSummary{}), ""); }

// The real-data verdicts this guards against: a thrust level of 0.51 (B77W) and winds of
// -40 to -80 m/s below 10,000 ft.
TEST(Plausibility, ValuesOutsideTheirBoundsAreNamed) {
  const std::string thrust = Implausible(With("thrust_level", 0.51));
  EXPECT_NE(thrust.find("thrust_level 0.51 outside [0.75, 1.6]"), std::string::npos) << thrust;
  EXPECT_NE(Implausible(With("dT_K", -40.0)), "");
  EXPECT_NE(Implausible(With("thrust_factor", 0.5)), "");
  EXPECT_NE(Implausible(With("wind_10000ft_mps", -80.0)), "");
  EXPECT_NE(Implausible(With("thrust_level", NAN)), "");
  EXPECT_NE(Implausible(With("lag_s", 40.0)), "");  // 4 steps of a 10 s grid (a real B744 climb)
  EXPECT_NE(Implausible(With("lag_s", -20.0)), "");
  FitSummary two = With("thrust_level", 0.5);
  two.parameters["dT_K"] = 50.0;
  const std::string both = Implausible(two);
  EXPECT_NE(both.find("; "), std::string::npos) << both;
}

TEST(Plausibility, PerFlightParametersAreJudgedByTheirExtremes) {
  FitSummary f = With("wind_sea_level_mps", 0.0);  // the mean of +60 and -60 m/s
  f.parameter_range["wind_sea_level_mps"] = {-60.0, 60.0};
  const std::string why = Implausible(f);
  EXPECT_NE(why.find("from -60 to 60 over the flights"), std::string::npos) << why;
  f.parameter_range["wind_sea_level_mps"] = {-12.0, 9.0};
  EXPECT_EQ(Implausible(f), "");
}

// The blind study's effect sizes (validate.cc): winds to 35 kt at 10,000 ft, ISA +-20 K,
// derates of 8-20 %, thrust levels x0.80-1.25 about the calibrated CFM56-5B4 level, flaps to
// 0.03, fuel flow to twice ICAO's. All must stay findable.
TEST(Plausibility, EveryEffectTheBlindStudySimulatesIsPlausible) {
  const double calibrated = 1.255;  // data/thrust_calibration.csv, CFM56-5B4
  for (const auto& [name, v] :
       std::vector<std::pair<std::string, double>>{{"wind_10000ft_mps", 35 * 0.514444},
                                                   {"wind_10000ft_mps", -35 * 0.514444},
                                                   {"dT_K", 20.0},
                                                   {"dT_K", -20.0},
                                                   {"thrust_factor", 0.80},
                                                   {"thrust_factor", 0.92},
                                                   {"thrust_level", std::exp(-0.22)},
                                                   {"thrust_level", calibrated * std::exp(0.22)},
                                                   {"flap_dcd0", 0.03},
                                                   {"fuel_factor", 2.0},
                                                   {"fuel_factor", 1.0},
                                                   // velocity 2-3 s late; the independent simulator's 2-12 s
                                                   {"lag_s", 3.0},
                                                   {"lag_s", -12.0}})
    EXPECT_EQ(Implausible(With(name, v)), "") << name << " " << v;
}

}  // namespace
}  // namespace ste::gap
