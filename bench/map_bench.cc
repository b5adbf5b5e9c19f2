// MAP time of the STE model on simulated B744 climbs (3,000-10,000 ft, ~1 s
// ADS-B updates): one flight and 20 flights, single-threaded; and one log
// density + gradient evaluation per time step (the sampler's unit of work).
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

void BM_LogDensityGradient(benchmark::State& state, model::ModelKind kind) {
  const auto flights = Flights(static_cast<int>(state.range(0)));
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  model::ModelOptions mo;
  mo.SetKind(kind);
  const model::SteModel m = model::BuildSteModel(ac, flights, mo);
  model::SteLogDensity target(m);
  const Eigen::VectorXd u = target.ToUnconstrained(m.program.initial(), 0.05);
  Eigen::VectorXd g;
  for (auto _ : state) benchmark::DoNotOptimize(target.Evaluate(u, &g));
  state.counters["steps"] = m.num_steps();
  state.counters["ns_per_step"] = benchmark::Counter(m.num_steps() * 1e-9,
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(BM_Map, kinematic_local, model::ModelKind::kKinematic, fit::GlobalStart::kNever)
    ->Arg(1)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Map, kinematic_auto, model::ModelKind::kKinematic, fit::GlobalStart::kAuto)
    ->Arg(1)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Map, paper_local, model::ModelKind::kPaper, fit::GlobalStart::kNever)
    ->Arg(1)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LogDensityGradient, kinematic, model::ModelKind::kKinematic)->Arg(1)->Arg(20);
BENCHMARK_CAPTURE(BM_LogDensityGradient, paper, model::ModelKind::kPaper)->Arg(1)->Arg(20);

}  // namespace

BENCHMARK_MAIN();
