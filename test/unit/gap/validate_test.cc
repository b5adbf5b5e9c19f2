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
  o.gap.candidates = {model::effects::Config(), model::effects::Derate()};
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

// The found-shrink median by hand: only sets whose top-1 verdict is their own
// effect and that had a gap count (here 0.9, 0.5 and 1.0: median 0.9); a miss,
// a "none" set and a found set without a gap are left out.
TEST(Validate, FoundShrinkIsTheMedianOverFoundSetsWithAGap) {
  ValidationResult r;
  auto add = [&](const std::string& truth, const std::string& verdict, double gap_before, double shrink) {
    ValidationCase c;
    c.truth = truth;
    c.verdict = {verdict};
    Effect e;
    if (FromString(truth, &e)) c.truth_effects = {e};
    if (FromString(verdict, &e)) c.chosen = {e};
    c.gap_before = gap_before;
    c.shrink = shrink;
    r.cases.push_back(c);
  };
  add("config", "config", 1.2, 0.9);
  add("lag", "lag", 0.3, 0.5);
  add("bank", "bank", 0.2, 1.0);
  add("bank", "bank", -0.1, 0.0);  // no gap to shrink
  add("lag", "none", 0.4, 0.0);    // missed
  add("none", "none", 0.1, 0.0);
  const auto [median, sets] = FoundShrink(r);
  EXPECT_EQ(sets, 3);
  EXPECT_DOUBLE_EQ(median, 0.9);
  add("config", "config", 2.0, 0.6);  // four sets: the mean of the middle two, (0.6 + 0.9) / 2
  EXPECT_DOUBLE_EQ(FoundShrink(r).first, 0.75);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(ValidationJson(r))["found_shrink"]["median"].get<double>(), 0.75);
}

}  // namespace
}  // namespace ste::gap
