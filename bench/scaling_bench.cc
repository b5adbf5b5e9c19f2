// How the kinematic model's cost grows with the data: per size (100 to
// 1,000,000 time steps of simulated B744 climbs), the model's build time and
// memory, the time of one log density + gradient on 1 and 2 threads, and, up
// to --ess-max-steps, the sampling time per effective sample of C_D0 and e
// (NUTS from the MAP point). Prints a Markdown table; the figures are wall
// times on the machine it runs on.
//
//   build-bench/bench/scaling_bench [--max-steps 1000000] [--ess-max-steps 10000]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "ste/fit/map_fit.h"
#include "ste/fit/posterior.h"
#include "ste/model/log_density.h"
#include "ste/sim/simulator.h"
#include "ste/trajectory/preprocess.h"

namespace {

using namespace ste;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Resident set size [MiB] from /proc/self/statm.
double RssMiB() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// Simulated climbs until `steps` time steps; below one flight a narrower window.
std::vector<trajectory::FlightSeries> Flights(const aircraft::AircraftSpec& ac, long steps) {
  std::vector<trajectory::FlightSeries> out;
  trajectory::PreprocessOptions po;
  if (steps < 200) po.climb_ceiling_ft = po.climb_floor_ft + 1500;  // about 100 steps
  long have = 0;
  int seed = 1;
  while (have < steps) {
    sim::FleetOptions fo;
    fo.typecode = ac.typecode;
    fo.n_flights = 64;
    fo.seed = static_cast<uint64_t>(seed++);
    fo.cd0 = 0.025;
    fo.oswald_e = 0.92;
    for (const auto& f : sim::SimulateFleet(ac, fo)) {
      if (have >= steps) break;
      out.push_back(trajectory::Preprocess(f.observed, po));
      have += static_cast<long>(out.back().size());
    }
  }
  return out;
}

// Median wall time of one gradient [s] over repeats lasting about `budget_s`.
double GradientSeconds(const model::SteLogDensity& target, const Eigen::VectorXd& u, double budget_s) {
  Eigen::VectorXd g;
  std::vector<double> times;
  const auto t_all = Clock::now();
  while (times.size() < 5 || (Seconds(t_all) < budget_s && times.size() < 1000)) {
    const auto t0 = Clock::now();
    target.Evaluate(u, &g);
    times.push_back(Seconds(t0));
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  long max_steps = 1000000, ess_max_steps = 10000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--max-steps")) max_steps = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--ess-max-steps")) ess_max_steps = std::atol(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: %s [--max-steps N] [--ess-max-steps N]\n", argv[0]);
      return 64;
    }
  }
  const auto ac = aircraft::AircraftDatabase::Builtin().Find("B744");
  std::printf("| steps | flights | parameters | build s | model MiB | bytes/step | gradient 1 thread ms | ns/step | "
              "gradient 2 threads ms | speed-up | sampling s | ESS C_D0 | ESS e | s per ESS (min) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (long steps = 100; steps <= max_steps; steps *= 10) {
    const auto flights = Flights(ac, steps);
    const double rss0 = RssMiB();
    auto t0 = Clock::now();
    model::SteModel m = model::BuildSteModel(ac, flights, {});
    model::SteLogDensity target(m);
    const double build_s = Seconds(t0), rss = RssMiB() - rss0;
    const Eigen::VectorXd u = target.ToUnconstrained(m.program.initial(), 0.05);
    const double budget = 2.0;
    target.SetGradientThreads(1);
    const double g1 = GradientSeconds(target, u, budget);
    target.SetGradientThreads(2);
    const double g2 = GradientSeconds(target, u, budget);
    target.SetGradientThreads(1);
    std::string ess = "| | | |";
    if (m.num_steps() <= ess_max_steps) {
      fit::MapOptions mo;
      mo.compute_covariance = false;
      const fit::MapResult map = fit::FitMap(m, mo);
      mcmc::SamplerOptions so;
      so.chains = 2;
      so.warmup = 300;
      so.draws = 300;
      so.threads = 2;
      so.seed = 3;
      so.integrator = mcmc::SamplerOptions::kLeapfrog;
      t0 = Clock::now();
      const fit::Posterior p = fit::SamplePosterior(m, map, so, {}, nullptr);
      const double s = Seconds(t0);
      char buf[160];
      std::snprintf(buf, sizeof buf, "%.1f | %.0f | %.0f | %.3f |", s, p.cd0.ess_bulk, p.e.ess_bulk,
                    s / std::min(p.cd0.ess_bulk, p.e.ess_bulk));
      ess = buf;
    }
    std::printf("| %d | %zu | %d | %.2f | %.0f | %.0f | %.3f | %.0f | %.3f | %.2f | %s\n", m.num_steps(),
                flights.size(), m.program.num_parameters(), build_s, rss, rss * 1048576.0 / m.num_steps(), g1 * 1e3,
                g1 * 1e9 / m.num_steps(), g2 * 1e3, g1 / g2, ess.c_str());
    std::fflush(stdout);
  }
  return 0;
}
