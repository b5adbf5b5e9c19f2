// Option values are reported under the names typed on the command line.
#include "ste/fit/request_check.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ste::fit {
namespace {

TEST(CheckRequestValues, DefaultsPass) { EXPECT_EQ(CheckRequestValues(FitRequest{}), ""); }

TEST(CheckRequestValues, NamesOptionsAndValues) {
  FitRequest r;
  r.preprocess.climb_floor_ft = 12000;
  r.preprocess.climb_ceiling_ft = 10000;
  EXPECT_EQ(CheckRequestValues(r), "--climb-floor 12000: must be below --climb-ceiling 10000");
  r = FitRequest{};
  r.preprocess.climb_ceiling_ft = NAN;
  EXPECT_EQ(CheckRequestValues(r).rfind("--climb-ceiling nan: ", 0), 0u) << CheckRequestValues(r);
  r = FitRequest{};
  r.preprocess.grid_step_s = -1;
  EXPECT_EQ(CheckRequestValues(r).rfind("--grid-step -1: must be >= 0 s", 0), 0u) << CheckRequestValues(r);
  r = FitRequest{};
  r.model.e_min = 0.99;
  r.model.e_max = 0.5;
  EXPECT_EQ(CheckRequestValues(r), "--e-min 0.99: must be below --e-max 0.5");
  r = FitRequest{};
  r.model.dT_K = 50;
  EXPECT_EQ(CheckRequestValues(r), "--dT 50: must be within +-40 K");
  r = FitRequest{};
  r.model.cd0_prior_sd = 0;
  EXPECT_EQ(CheckRequestValues(r), "--cd0-prior-sd 0: must be > 0");
}

}  // namespace
}  // namespace ste::fit
