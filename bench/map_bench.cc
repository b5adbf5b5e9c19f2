// MAP time of the STE model on simulated B744 climbs (3,000-10,000 ft, ~1 s
// ADS-B updates): one flight and 20 flights, single-threaded; one log density
// (+ gradient) evaluation per time step (the sampler's unit of work); and the
// bare arithmetic of one kinematic step in doubles (the lower bound of the
// gradient's cost: the same formulas without autodiff or term dispatch).
#include <benchmark/benchmark.h>

#include "ste/fit/map_fit.h"
#include "ste/model/log_density.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace {

using namespace ste;

std::vector<trajectory::FlightSeries> Flights(int n) {
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  sim::FleetOptions fo;
  fo.typecode = "B744";
  fo.n_flights = n;
  fo.seed = 7;
  fo.cd0 = 0.025;
  fo.oswald_e = 0.92;
  std::vector<trajectory::FlightSeries> out;
  for (const auto& f : sim::SimulateFleet(ac, fo)) out.push_back(trajectory::Preprocess(f.observed, {}));
  return out;
}

void BM_Map(benchmark::State& state, model::ModelKind kind, fit::GlobalStart global) {
  const auto flights = Flights(static_cast<int>(state.range(0)));
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  model::ModelOptions mo;
  mo.SetKind(kind);
  fit::MapOptions o;
  o.global_start = global;
  o.compute_covariance = false;
  int steps = 0;
  for (const auto& f : flights) steps += static_cast<int>(f.size());
  for (auto _ : state) {
    model::SteModel m = model::BuildSteModel(ac, flights, mo);
    benchmark::DoNotOptimize(fit::FitMap(m, o).cost);
  }
  state.counters["steps"] = steps;
  state.counters["s_per_step"] = benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate |
                                                               benchmark::Counter::kInvert);
}

benchmark::Counter NsPerStep(int steps) {
  return benchmark::Counter(steps * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// One log density evaluation, with its gradient or without.
void BM_LogDensity(benchmark::State& state, model::ModelKind kind, bool gradient) {
  const auto flights = Flights(static_cast<int>(state.range(0)));
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  model::ModelOptions mo;
  mo.SetKind(kind);
  const model::SteModel m = model::BuildSteModel(ac, flights, mo);
  model::SteLogDensity target(m);
  const Eigen::VectorXd u = target.ToUnconstrained(m.program.initial(), 0.05);
  Eigen::VectorXd g;
  for (auto _ : state) benchmark::DoNotOptimize(target.Evaluate(u, gradient ? &g : nullptr));
  state.counters["steps"] = m.num_steps();
  state.counters["ns_per_step"] = NsPerStep(m.num_steps());
}

// The kinematic model's per-step formulas written as one loop over doubles:
// central differences, ISA temperature, the drag residual, the smoothness and
// the observation residuals, summed as squares.
void BM_BareStepArithmetic(benchmark::State& state) {
  const auto flights = Flights(static_cast<int>(state.range(0)));
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  model::ModelOptions mo;
  const model::SteModel m = model::BuildSteModel(ac, flights, mo);
  const double cd0 = 0.025, e = 0.8;
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t fi = 0; fi < flights.size(); ++fi) {
      const auto& f = flights[fi];
      const double inv_2dt = 0.5 / f.dt_s, mass = ac.mass_prior().mean_kg;
      for (size_t t = 1; t + 1 < f.size(); ++t) {
        const double h = f.altitude_m[t], v = f.tas_mps[t];
        const double vs = (f.altitude_m[t + 1] - f.altitude_m[t - 1]) * inv_2dt;
        const double a = (f.tas_mps[t + 1] - f.tas_mps[t - 1]) * inv_2dt;
        const double tau = physics::IsaAtmosphere::Temperature(h, 0.0);
        const double gamma = std::asin(vs / v);
        const auto s = model::EvaluateStep(m.context, cd0, e, mass - m.layout[fi].burned_kg[t], v, a, vs, tau, h, gamma);
        const double r_drag = s.delta_cd() / mo.sigma_cd;
        const double r_h = (f.altitude_m[t + 1] - 2 * h + f.altitude_m[t - 1]) * 0.3;
        const double r_v = (f.tas_mps[t + 1] - 2 * v + f.tas_mps[t - 1]) * 0.7;
        const double r_vs = (vs - f.vs_mps[t]) / mo.obs_sigma_vs_mps;
        const double r_obs_h = (h - f.altitude_m[t]) / mo.obs_sigma_h_m, r_obs_v = (v - f.tas_mps[t]);
        sum += r_drag * r_drag + r_h * r_h + r_v * r_v + r_vs * r_vs + r_obs_h * r_obs_h + r_obs_v * r_obs_v;
      }
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["ns_per_step"] = NsPerStep(m.num_steps());
}

BENCHMARK_CAPTURE(BM_Map, kinematic_local, model::ModelKind::kKinematic, fit::GlobalStart::kNever)
    ->Arg(1)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Map, kinematic_auto, model::ModelKind::kKinematic, fit::GlobalStart::kAuto)
    ->Arg(1)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Map, paper_local, model::ModelKind::kPaper, fit::GlobalStart::kNever)
    ->Arg(1)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LogDensity, gradient_kinematic, model::ModelKind::kKinematic, true)->Arg(1)->Arg(20);
BENCHMARK_CAPTURE(BM_LogDensity, gradient_paper, model::ModelKind::kPaper, true)->Arg(1)->Arg(20);
BENCHMARK_CAPTURE(BM_LogDensity, value_kinematic, model::ModelKind::kKinematic, false)->Arg(20);
BENCHMARK(BM_BareStepArithmetic)->Arg(20);

}  // namespace

BENCHMARK_MAIN();
