#include "ste/gap/validate.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "ste/sim/simulator.h"
#include "ste/units.h"

namespace ste::gap {
namespace {

// Draws a magnitude for the effect and switches it on; returns its description.
std::string SetEffect(const std::string& name, std::mt19937_64& rng, sim::Effects* e) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  char buf[64];
  const double sign = u(rng) < 0.5 ? -1.0 : 1.0;
  if (name == "wind") {
    const double kt = sign * (15.0 + 20.0 * u(rng));
    e->wind_ref_mps = kt * units::kKnot_mps;
    std::snprintf(buf, sizeof buf, "%.0f kt at 10000 ft", kt);
  } else if (name == "temperature") {
    e->temperature_dT_K = sign * (8.0 + 12.0 * u(rng));
    std::snprintf(buf, sizeof buf, "%+.1f K", e->temperature_dT_K);
  } else if (name == "derate") {
    e->derate = 0.08 + 0.12 * u(rng);
    std::snprintf(buf, sizeof buf, "%.0f %% thrust reduction", 100 * e->derate);
  } else if (name == "bank") {
    e->bank_rad = (25.0 + 10.0 * u(rng)) * units::kDeg_rad;
    e->bank_duration_s = 120.0 + 60.0 * u(rng);
    std::snprintf(buf, sizeof buf, "%.0f deg bank, %.0f s", e->bank_rad / units::kDeg_rad, e->bank_duration_s);
  } else if (name == "config") {
    e->config_dcd0 = 0.015 + 0.015 * u(rng);
    std::snprintf(buf, sizeof buf, "flap dC_D0 %.3f below 4000 ft", e->config_dcd0);
  } else if (name == "fuelburn") {
    e->fuelburn = 1.0 + u(rng);
    std::snprintf(buf, sizeof buf, "%.1f x ICAO flow", e->fuelburn);
  } else if (name == "lag") {
    e->lag_s = 2.0 + u(rng);
    std::snprintf(buf, sizeof buf, "velocity %.1f s late", e->lag_s);
  } else {
    return "none";
  }
  return buf;
}

}  // namespace

ValidationResult RunValidation(const ValidateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ValidationResult res;
  std::mt19937_64 rng(o.seed);
  int index = 0;
  const int total = static_cast<int>(o.effects.size()) * o.sets_per_effect;
  for (const std::string& effect : o.effects)
    for (int s = 0; s < o.sets_per_effect; ++s, ++index) {
      ValidationCase c;
      c.type = o.types[index % o.types.size()];
      c.truth = effect;
      const auto ac = aircraft::AircraftDatabase::Builtin().Find(c.type);
      sim::FleetOptions fo;
      fo.typecode = c.type;
      fo.n_flights = o.flights_per_set;
      fo.seed = rng();
      c.magnitude = SetEffect(effect, rng, &fo.base.effects);
      if (o.gap.progress) o.gap.progress("validation set " + std::to_string(index + 1) + "/" + std::to_string(total) +
                                         ": " + c.type + ", " + c.magnitude);
      std::vector<trajectory::FlightSeries> flights;
      for (const auto& f : sim::SimulateFleet(ac, fo)) {
        trajectory::FlightSeries fs = trajectory::Preprocess(f.observed, o.gap.preprocess);
        fs.file = c.type + "_" + std::to_string(flights.size());
        flights.push_back(std::move(fs));
        c.true_cd0 = f.truth.cd0.back();  // clean C_D0 above the flap altitude
      }
      model::ModelOptions mo;
      mo.fuel_burn = false;  // like the simulator without the fuel effect: constant mass
      GapOptions go = o.gap;
      go.progress = nullptr;
      go.seed = rng();
      const GapReport r = Diagnose(ac, flights, mo, go);
      c.verdict = r.verdict;
      c.gap_significant = r.gap_significant;
      c.gap_before = r.gap_before;
      c.gap_after = r.gap_after;
      c.shrink = r.shrink;
      c.cd0_before = r.base.cd0;
      c.cd0_after = c.cd0_before;
      for (const Candidate& k : r.candidates)
        if (!r.verdict.empty() && k.effect == r.verdict.front()) c.cd0_after = k.fit.cd0;
      c.seconds = r.seconds;
      res.confusion[c.truth][c.verdict.front()]++;
      res.cases.push_back(c);
    }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::string ValidationJson(const ValidationResult& r) {
  nlohmann::json j;
  j["seconds"] = r.seconds;
  j["confusion"] = r.confusion;
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& c : r.cases)
    cases.push_back({{"type", c.type}, {"truth", c.truth}, {"magnitude", c.magnitude}, {"verdict", c.verdict},
                     {"gap_significant", c.gap_significant}, {"gap_before", c.gap_before},
                     {"gap_after", c.gap_after}, {"shrink", c.shrink}, {"true_cd0", c.true_cd0},
                     {"cd0_before", c.cd0_before}, {"cd0_after", c.cd0_after}, {"seconds", c.seconds}});
  j["cases"] = cases;
  return j.dump(2) + "\n";
}

std::string ValidationMarkdown(const ValidationResult& r) {
  std::ostringstream s;
  std::vector<std::string> verdicts;
  for (const auto& [truth, row] : r.confusion)
    for (const auto& [v, n] : row)
      if (std::find(verdicts.begin(), verdicts.end(), v) == verdicts.end()) verdicts.push_back(v);
  std::sort(verdicts.begin(), verdicts.end());
  s << "Confusion matrix (rows: simulated effect, columns: top-1 diagnosis), " << r.cases.size() << " flight sets, "
    << static_cast<int>(r.seconds) << " s.\n\n| truth |";
  for (const auto& v : verdicts) s << " " << v << " |";
  s << " correct | median shrink | median C_D0 error before -> after |\n|---|";
  for (size_t i = 0; i < verdicts.size() + 3; ++i) s << "---|";
  s << "\n";
  for (const auto& [truth, row] : r.confusion) {
    s << "| " << truth << " |";
    int n = 0, ok = 0;
    for (const auto& v : verdicts) {
      const auto it = row.find(v);
      const int k = it == row.end() ? 0 : it->second;
      s << " " << k << " |";
      n += k;
      if (v == truth) ok += k;
    }
    std::vector<double> shrink, before, after;
    for (const auto& c : r.cases)
      if (c.truth == truth) {
        shrink.push_back(c.shrink);
        before.push_back(c.cd0_before / c.true_cd0 - 1);
        after.push_back(c.cd0_after / c.true_cd0 - 1);
      }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? NAN : v[v.size() / 2];
    };
    char buf[160];
    std::snprintf(buf, sizeof buf, " %d/%d | %.0f %% | %+.0f %% -> %+.0f %% |", ok, n, 100 * median(shrink),
                  100 * median(before), 100 * median(after));
    s << buf << "\n";
  }
  return s.str();
}

}  // namespace ste::gap
