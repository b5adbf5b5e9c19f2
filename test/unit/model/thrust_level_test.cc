// The thrust level f (T = f T_max): the drag residual with a sampled level
// against central differences, a held level as the same residual, the
// log-normal prior against its density written out, and the model's layout
// with and without the level.
#include <gtest/gtest.h>

#include <cmath>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/ste_model.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"
#include "gradient_check_util.h"

namespace ste::model {
namespace {
using test_support::A320Context;
using test_support::ExpectGradientOk;
using test_support::EvaluateCost;



TEST(ThrustLevel, LevelResidualGradientMatchesCentralDifferences) {
  const AeroContext ctx = A320Context();
  for (double f : {0.8, 1.0, 1.25})
    for (double tau_obs : {-1.0, 270.0})
      ExpectGradientOk(KinematicLevelDragResidual::Create(ctx, 0.005, 1.0, 80.0, tau_obs, 0.0),
                       {{0.021, 0.85}, {65000}, {1992, 140.0}, {2000, 140.3}, {2008, 140.5}, {f}});
}

TEST(ThrustLevel, HeldLevelEqualsSampledLevelAtTheSameValue) {
  // T = s T_max through the context equals the parameter f = s, and f = 1
  // equals the residual without a level.
  AeroContext ctx = A320Context();
  const std::vector<std::vector<double>> states = {{0.021, 0.85}, {65000}, {1992, 140.0}, {2000, 140.3}, {2008, 140.5}};
  auto with_level = [&](double f) {
    auto b = states;
    b.push_back({f});
    return EvaluateCost(KinematicLevelDragResidual::Create(ctx, 0.005, 1.0, 80.0, -1.0, 0.0), b);
  };
  const double plain = EvaluateCost(KinematicDragResidual::Create(ctx, 0.005, 1.0, 80.0, -1.0, 0.0), states);
  EXPECT_EQ(with_level(1.0), plain);
  AeroContext held = ctx;
  held.thrust_scale = 1.17;
  const double scaled = EvaluateCost(KinematicDragResidual::Create(held, 0.005, 1.0, 80.0, -1.0, 0.0), states);
  EXPECT_NEAR(scaled, with_level(1.17), 1e-12 * std::fabs(scaled));
  EXPECT_GT(scaled, plain);  // more thrust, more drag implied by the energy balance
}

// The wind's rate enters the energy balance as acceleration: a residual with
// dW/dt = w equals one whose latent dV/dt is larger by w, and its gradient
// matches central differences.
TEST(WindShear, EntersAsInertialAcceleration) {
  const AeroContext ctx = A320Context();
  const double w = 0.05, dt = 1.0;
  const std::vector<std::vector<double>> base = {{0.021, 0.85}, {65000}, {1992, 140.0}, {2000, 140.3}, {2008, 140.5}};
  auto shifted = base;  // V(t+1) - V(t-1) larger by 2 dt w: dV/dt larger by w
  shifted[4][1] += 2 * dt * w;
  const double with_wind = EvaluateCost(KinematicDragResidual::Create(ctx, 0.005, dt, 80.0, -1.0, 0.0, w), base);
  const double moved = EvaluateCost(KinematicDragResidual::Create(ctx, 0.005, dt, 80.0, -1.0, 0.0), shifted);
  EXPECT_NEAR(with_wind, moved, 1e-9 * std::fabs(moved));
  EXPECT_LT(with_wind, EvaluateCost(KinematicDragResidual::Create(ctx, 0.005, dt, 80.0, -1.0, 0.0), base));
  ExpectGradientOk(KinematicDragResidual::Create(ctx, 0.005, dt, 80.0, -1.0, 0.0, w), base);
  auto with_level = base;
  with_level.push_back({1.1});
  ExpectGradientOk(KinematicLevelDragResidual::Create(ctx, 0.005, dt, 80.0, 270.0, 0.0, -w), with_level);
}

TEST(ThrustLevel, LogNormalPriorIsTheDensityInF) {
  // -log p(f) = (log f - mu)^2 / (2 s^2) + log f + const: differences of the
  // cost 0.5 r^2 between two values of f equal differences of -log p.
  const double mu = std::log(1.2), s = 0.1;
  auto neg_log_p = [&](double f) { return 0.5 * std::pow((std::log(f) - mu) / s, 2) + std::log(f); };
  auto cost = [&](double f) {
    const double r = EvaluateCost(LogNormalPrior::Create(mu, s), {{f}});
    return 0.5 * r * r;
  };
  for (double f : {0.9, 1.1, 1.3, 1.6}) EXPECT_NEAR(cost(f) - cost(1.2), neg_log_p(f) - neg_log_p(1.2), 1e-12);
  // Its mode is exp(mu - s^2), below the median exp(mu).
  EXPECT_LT(cost(std::exp(mu - s * s)), cost(std::exp(mu - s * s) * 1.001));
  EXPECT_LT(cost(std::exp(mu - s * s)), cost(std::exp(mu - s * s) * 0.999));
  ExpectGradientOk(LogNormalPrior::Create(mu, s), {{1.13}});
}

std::vector<trajectory::FlightSeries> Flights(int n) { return test_support::SimulatedA320Climbs(n, 3); }

TEST(ThrustLevel, ModelHasABlockOnlyWhenSampled) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  const auto flights = Flights(2);
  ModelOptions held;
  held.thrust_level.mean = 1.2;
  const SteModel a = BuildSteModel(ac, flights, held);
  EXPECT_EQ(a.thrust_level_block, -1);
  EXPECT_EQ(a.context.thrust_scale, 1.2);
  EXPECT_EQ(a.ThrustLevel(a.program.initial().data()), 1.2);
  ModelOptions sampled = held;
  sampled.thrust_level.log_sd = 0.05;
  const SteModel b = BuildSteModel(ac, flights, sampled);
  ASSERT_GE(b.thrust_level_block, 0);
  EXPECT_EQ(b.context.thrust_scale, 1.0);
  EXPECT_EQ(b.program.num_parameters(), a.program.num_parameters() + 1);
  // At f = 1.2 the sampled model's drag terms equal the held model's.
  std::vector<double> xb = b.program.initial();
  ASSERT_EQ(b.ThrustLevel(xb.data()), 1.2);
  const auto sa = a.Steps(a.program.initial().data(), 0), sb = b.Steps(xb.data(), 0);
  ASSERT_EQ(sa.size(), sb.size());
  for (size_t t = 0; t < sa.size(); ++t) EXPECT_NEAR(sa[t].thrust_N, sb[t].thrust_N, 1e-9 * sa[t].thrust_N);
  // The paper's model holds f.
  ModelOptions paper = sampled;
  paper.SetKind(ModelKind::kPaper);
  EXPECT_FALSE(paper.EffectiveThrustLevel().sampled());
}

TEST(ThrustLevel, OptionsAreValidated) {
  ModelOptions o;
  std::string why;
  o.thrust_level.mean = 0.3;
  EXPECT_FALSE(o.Validate(&why));
  o.thrust_level.mean = 1.1;
  o.thrust_level.log_sd = -0.1;
  EXPECT_FALSE(o.Validate(&why));
  o.thrust_level.log_sd = 0.1;
  EXPECT_TRUE(o.Validate(&why)) << why;
}

}  // namespace
}  // namespace ste::model
