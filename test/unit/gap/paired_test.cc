// The paired comparison of two models' held-out block misfits: it cancels the
// noise the pairs share, its score is standard normal when the two models
// predict alike (so the threshold's false-alarm rate is what it claims), and
// it finds a real difference far smaller than the shared noise.
#include "ste/gap/paired.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ste/gap/effects.h"

namespace ste::gap {
namespace {

// Two models' block misfits on `flights` flights of `blocks` blocks: a shared
// part (the observation noise of the block, sd `shared_sd`), each model's own
// prediction error (sd 0.05) and b better than a by `b_gain`.
std::pair<HeldOutMisfit, HeldOutMisfit> Blocks(std::mt19937_64& rng, int flights, int blocks, double shared_sd,
                                               double b_gain) {
  std::normal_distribution<double> n01;
  HeldOutMisfit a, b;
  a.blocks.resize(flights);
  b.blocks.resize(flights);
  for (int i = 0; i < flights; ++i)
    for (int k = 0; k < blocks; ++k) {
      const double shared = 2.0 + shared_sd * n01(rng);
      a.blocks[i].push_back(shared + 0.05 * n01(rng));
      b.blocks[i].push_back(shared - b_gain + 0.05 * n01(rng));
    }
  return {a, b};
}

TEST(ComparePaired, TheScoreIsStandardNormalWhenTheModelsPredictAlike) {
  std::mt19937_64 rng(11);
  const int reps = 4000;
  int above = 0;
  double sum = 0, sum2 = 0;
  for (int r = 0; r < reps; ++r) {
    const auto [a, b] = Blocks(rng, 5, 8, 1.0, 0.0);
    const PairedGain g = ComparePaired(a, b);
    ASSERT_EQ(g.pairs, 40);
    above += g.score >= 1.96;
    sum += g.score;
    sum2 += g.score * g.score;
  }
  // One-sided rate at 1.96: 0.025 for a normal score; with 40 pairs the t
  // distribution's tail is 0.0286. Binomial sd over 4000 reps: 0.0026.
  const double rate = static_cast<double>(above) / reps;
  EXPECT_NEAR(rate, 0.0286, 4 * std::sqrt(0.0286 * (1 - 0.0286) / reps));
  EXPECT_NEAR(sum / reps, 0.0, 4 * 1.03 / std::sqrt(reps));
  EXPECT_NEAR(sum2 / reps, 40.0 / 38.0, 0.1);  // variance of t with 39 degrees of freedom
}

TEST(ComparePaired, TheSharedNoiseCancels) {
  // A gain of 0.1 per step under shared noise of sd 2 (twenty times larger):
  // the pairs see it at an expected score of 0.1 / (0.05 sqrt(2) / sqrt(40)) =
  // 8.9, so that 1.96 is missed with a chance of about 1e-11 per set; the
  // unpaired block means would see a score of about 0.2.
  std::mt19937_64 rng(12);
  for (int r = 0; r < 50; ++r) {
    const auto [a, b] = Blocks(rng, 5, 8, 2.0, 0.1);
    const PairedGain g = ComparePaired(a, b);
    EXPECT_GT(g.score, 1.96);
    EXPECT_NEAR(g.gain, 0.1, 5 * 0.05 * std::sqrt(2.0 / 40));  // 5 sd of the mean difference
    const PairedGain back = ComparePaired(b, a);
    EXPECT_DOUBLE_EQ(back.gain, -g.gain);
  }
}

TEST(ComparePaired, OnlyBlocksBothHaveArePaired) {
  HeldOutMisfit a, b;
  a.blocks = {{1.0, 2.0, NAN}, {3.0}};
  b.blocks = {{0.5, 1.0, 1.0}};
  const PairedGain g = ComparePaired(a, b);
  EXPECT_EQ(g.pairs, 2);  // the NaN block and the flight b lacks are left out
  EXPECT_DOUBLE_EQ(g.gain, 0.75);
  EXPECT_TRUE(ComparePaired(HeldOutMisfit{}, b).se > 1e300);
  EXPECT_EQ(ComparePaired(HeldOutMisfit{}, b).score, 0.0);
}

TEST(ConfoundedFamily, TheThrustSideEffectsShareOneFamilyAndTheShapedOnesHaveNone) {
  const ConfoundedFamily* f = FamilyOf(model::effects::Derate());
  ASSERT_NE(f, nullptr);
  for (Effect e : {model::effects::Thrust(), model::effects::Temperature(), model::effects::FuelBurn()}) EXPECT_EQ(FamilyOf(e), f);
  for (Effect e : {model::effects::Wind(), model::effects::Bank(), model::effects::Config(), model::effects::Lag(), model::effects::Compressibility()})
    EXPECT_EQ(FamilyOf(e), nullptr) << ToString(e);
  EXPECT_NE(std::string(f->separated_by).find("mass"), std::string::npos);
}

}  // namespace
}  // namespace ste::gap
