// The blind study's measure of an effect's mark: the base model's misfit on a
// set against its effect-free twin (same seed). Flaps below 4,000 ft (dC_D0
// 0.015-0.03) leave a strong mark in the drag channel; a 10-20 % derate in a
// 3,000-10,000 ft climb only shifts C_D0 and mass against their priors and
// leaves none; a "none" set has no twin and no mark.
#include "ste/gap/validate.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace ste::gap {
namespace {

TEST(Validate, MarkIsMeasuredAgainstTheEffectFreeTwin) {
  ValidateOptions o;
  o.types = {"A320"};
  o.effects = {"none", "config", "derate"};
  o.sets_per_effect = 1;
  o.flights_per_set = 3;
  o.seed = 5;
  o.gap.candidates = {Effect::kConfig, Effect::kDerate};
  o.gap.reference_per_flight = 2;
  const ValidationResult r = RunValidation(o);
  ASSERT_EQ(r.cases.size(), 3u);
  const ValidationCase& none = r.cases[0];
  const ValidationCase& config = r.cases[1];
  const ValidationCase& derate = r.cases[2];
  EXPECT_EQ(none.truth, "none");
  EXPECT_FALSE(none.leaves_mark);
  EXPECT_EQ(none.mark, 0.0);

  EXPECT_EQ(config.truth, "config");
  EXPECT_GT(config.mark_se, 0.0);
  EXPECT_TRUE(config.leaves_mark) << "mark " << config.mark << " +- " << config.mark_se << " over "
                                  << config.twin_misfit;
  EXPECT_GT(config.mark, o.gap.min_gap_se * config.mark_se);

  EXPECT_EQ(derate.truth, "derate");
  EXPECT_FALSE(derate.leaves_mark) << "mark " << derate.mark << " +- " << derate.mark_se << " over " << derate.twin_misfit;

  // The marked accuracy counts the "none" set and the flap set only.
  const auto [ok, n] = MarkedAccuracy(r);
  EXPECT_EQ(n, 2);
  int expected_ok = 0;
  for (const auto* c : {&none, &config}) expected_ok += c->verdict.front() == c->truth;
  EXPECT_EQ(ok, expected_ok);

  const auto j = nlohmann::json::parse(ValidationJson(r));
  EXPECT_EQ(j["marked_top1"]["total"], 2);
  EXPECT_EQ(j["cases"][1]["leaves_mark"], true);
  EXPECT_NE(ValidationMarkdown(r).find("correct where marked"), std::string::npos);
}

}  // namespace
}  // namespace ste::gap
