// Central-difference check of a Ceres cost function's Jacobian, shared by the
// model's residual tests.
#pragma once

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/residuals.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace ste::model::test_support {

// The A320's aircraft constants with the smooth thrust form: the context of the
// residual tests.
inline AeroContext A320Context() {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("A320");
  AeroContext c;
  c.wing_area_m2 = ac.wing_area_m2;
  c.aspect_ratio = ac.aspect_ratio;
  c.thrust = ac.MakeThrust(physics::ThrustForm::kSmooth);
  return c;
}

// A320 climbs of a simulated fleet preprocessed over 5,000-6,500 ft: a small
// model for dense checks of the model's structure and gradients.
inline std::vector<trajectory::FlightSeries> SimulatedA320Climbs(int n_flights, uint64_t seed,
                                                                 sim::FleetOptions fo = {}) {
  fo.typecode = "A320";
  fo.n_flights = n_flights;
  fo.seed = seed;
  std::vector<trajectory::FlightSeries> out;
  for (const auto& f : sim::SimulateFleet(aircraft::AircraftDatabase::Builtin().Find("A320"), fo)) {
    trajectory::PreprocessOptions po;
    po.climb_floor_ft = 5000;
    po.climb_ceiling_ft = 6500;
    out.push_back(trajectory::Preprocess(f.observed, po));
  }
  return out;
}

// The single residual of `cost` at `blocks` (the cost is owned and deleted).
inline double EvaluateCost(ceres::CostFunction* cost, std::vector<std::vector<double>> blocks) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  std::vector<const double*> p;
  for (auto& b : blocks) p.push_back(b.data());
  double r = NAN;
  EXPECT_TRUE(cost->Evaluate(p.data(), &r, nullptr));
  return r;
}

// Compares the autodiff Jacobian of a cost with central finite differences.
// Step h = 1e-6 max(1, |x|) per parameter, or `abs_step` for the parameters that
// set the vertical speed (`vs_params`: block, element) when given: near ROC = 0
// the smooth |x| bends within 1e-3 ft/min (5e-6 m/s), so the step must stay
// below that scale or the difference straddles the bend.
// Tolerance: tol relative, plus the round-off bound 100 eps |r| / h.
inline void ExpectGradientOk(ceres::CostFunction* cost, std::vector<std::vector<double>> blocks, double abs_step = 0,
                      std::vector<std::pair<size_t, size_t>> vs_params = {}, double tol = 1e-6) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  const int nr = cost->num_residuals();
  std::vector<const double*> params;
  for (auto& b : blocks) params.push_back(b.data());
  std::vector<std::vector<double>> jac(blocks.size());
  std::vector<double*> jac_ptrs;
  for (size_t i = 0; i < blocks.size(); ++i) {
    jac[i].resize(nr * blocks[i].size());
    jac_ptrs.push_back(jac[i].data());
  }
  std::vector<double> r0(nr), rp(nr), rm(nr);
  ASSERT_TRUE(cost->Evaluate(params.data(), r0.data(), jac_ptrs.data()));
  for (size_t i = 0; i < blocks.size(); ++i)
    for (size_t c = 0; c < blocks[i].size(); ++c) {
      const double x0 = blocks[i][c];
      const bool sets_vs = std::find(vs_params.begin(), vs_params.end(), std::make_pair(i, c)) != vs_params.end();
      const double h = (abs_step > 0 && sets_vs) ? abs_step : 1e-6 * std::max(1.0, std::fabs(x0));
      blocks[i][c] = x0 + h;
      ASSERT_TRUE(cost->Evaluate(params.data(), rp.data(), nullptr));
      blocks[i][c] = x0 - h;
      ASSERT_TRUE(cost->Evaluate(params.data(), rm.data(), nullptr));
      blocks[i][c] = x0;
      for (int j = 0; j < nr; ++j) {
        const double fd = (rp[j] - rm[j]) / (2 * h);
        const double ad = jac[i][j * blocks[i].size() + c];
        const double roundoff = 100 * 2.2e-16 * std::fabs(r0[j]) / h;
        EXPECT_LE(std::fabs(fd - ad), tol * std::max(std::fabs(fd), std::fabs(ad)) + roundoff)
            << "block " << i << " element " << c << " residual " << j << ": autodiff " << ad << " vs fd " << fd;
      }
    }
}

}  // namespace ste::model::test_support
