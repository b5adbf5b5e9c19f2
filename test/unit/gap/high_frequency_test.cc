// The short-range variance (variogram at a lag of a few steps) that scales the
// gap's reference to the data's own noise: it recovers the variance of white
// residuals, a smooth misfit of the size an effect leaves hardly moves it, and
// it never pairs steps across flights or gaps.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ste/gap/misfit.h"

namespace ste::gap {
namespace {

std::vector<StepMisfit> Residuals(std::mt19937_64& rng, int flights, int steps, double sd, double smooth_amplitude) {
  std::normal_distribution<double> n01;
  std::vector<StepMisfit> out;
  for (int f = 0; f < flights; ++f)
    for (int t = 1; t <= steps; ++t) {
      StepMisfit m;
      m.flight = f;
      m.step = t;
      for (int c = 0; c < kNumChannels; ++c) {
        // A misfit with a 120-step period: an effect's shape over minutes.
        m.r[c] = sd * n01(rng) + smooth_amplitude * std::sin(2 * M_PI * t / 120.0);
        m.sq[c] = m.r[c] * m.r[c];
      }
      out.push_back(m);
    }
  return out;
}

TEST(HighFrequencyVariance, RecoversTheVarianceOfWhiteResiduals) {
  std::mt19937_64 rng(5);
  const auto m = Residuals(rng, 6, 400, 1.7, 0.0);
  const auto v = HighFrequencyVariance(m);
  // 2394 pairs: the estimate's relative sd is about sqrt(1.5 / 2394) = 2.5 %.
  for (int c = 0; c < kNumChannels; ++c) EXPECT_NEAR(v[c] / (1.7 * 1.7), 1.0, 4 * 0.025) << ChannelName(c);
}

TEST(HighFrequencyVariance, ASmoothMisfitBarelyAddsToIt) {
  // A sine of amplitude 3 (4.5 in mean square, four times the noise's
  // variance 1) adds (2 pi / 120)^2 * 4.5 / 2 = 0.006 to the estimate.
  std::mt19937_64 rng(6);
  const auto v = HighFrequencyVariance(Residuals(rng, 6, 400, 1.0, 3.0));
  for (int c = 0; c < kNumChannels; ++c) EXPECT_NEAR(v[c], 1.0, 0.1) << ChannelName(c);
}

TEST(HighFrequencyVariance, AtALagOfThreeStepsTooForWhiteNoise) {
  // The lag the diagnosis uses: still the noise variance; the 120-step sine of
  // amplitude 3 adds A^2 (1 - cos(2 pi 3 / 120)) / 2 = 0.055.
  std::mt19937_64 rng(7);
  const auto white = HighFrequencyVariance(Residuals(rng, 6, 400, 1.7, 0.0), 3);
  for (int c = 0; c < kNumChannels; ++c) EXPECT_NEAR(white[c] / (1.7 * 1.7), 1.0, 4 * 0.025) << ChannelName(c);
  const auto smooth = HighFrequencyVariance(Residuals(rng, 6, 400, 1.0, 3.0), 3);
  for (int c = 0; c < kNumChannels; ++c) EXPECT_NEAR(smooth[c], 1.055, 0.1) << ChannelName(c);
}

TEST(HighFrequencyVariance, PairsOnlyConsecutiveStepsOfOneFlight) {
  std::vector<StepMisfit> m(4);
  m[0].flight = 0, m[0].step = 1, m[0].r[kAltitude] = 0.0;
  m[1].flight = 0, m[1].step = 2, m[1].r[kAltitude] = 2.0;   // pair: (2 - 0)^2 / 2 = 2
  m[2].flight = 0, m[2].step = 5, m[2].r[kAltitude] = 100.0; // after a gap: not paired
  m[3].flight = 1, m[3].step = 6, m[3].r[kAltitude] = -50.0; // another flight: not paired
  const auto v = HighFrequencyVariance(m);
  EXPECT_DOUBLE_EQ(v[kAltitude], 2.0);
  EXPECT_TRUE(std::isnan(HighFrequencyVariance({})[kSpeed]));
}

}  // namespace
}  // namespace ste::gap
