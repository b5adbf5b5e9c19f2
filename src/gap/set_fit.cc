#include "ste/gap/set_fit.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "ste/fit/map_fit.h"

namespace ste::gap {

namespace {
bool HasAlternativeForm(const model::EffectTerms& effects) { return gap::HasAlternativeForm(effects.active); }
}  // namespace

model::ModelOptions WithFormOf(model::ModelOptions options, const FitSummary& fit) {
  options.effects.config_at_acceleration = HasAlternativeForm(options.effects) && fit.flaps_at_acceleration;
  return options;
}

SetFit FitSet(const aircraft::AircraftSpec& ac, std::vector<trajectory::FlightSeries> flights,
              const model::ModelOptions& options, StreamShift lag, const FitStart& start, bool global) {
  const int lag_steps = lag.steps;
  if (lag_steps != 0)
    for (auto& f : flights) f = ShiftStream(f, lag);
  auto model_ptr = std::make_shared<model::SteModel>(model::BuildSteModel(ac, flights, options));
  model::SteModel& m = *model_ptr;
  std::vector<double>& x0 = m.program.mutable_initial();
  const int polar = m.program.block(m.polar_block).offset;
  if (start.from != nullptr && lag_steps == 0) {
    std::map<std::string, int> by_name;
    for (size_t b = 0; b < start.from->program.blocks().size(); ++b) by_name[start.from->program.block(b).name] = b;
    for (const model::ParameterBlock& b : m.program.blocks()) {
      auto it = by_name.find(b.name);
      if (it == by_name.end() || start.from->program.block(it->second).size != b.size) continue;
      const int off = start.from->program.block(it->second).offset;
      for (int i = 0; i < b.size; ++i) x0[b.offset + i] = (*start.from_x)[off + i];
    }
  }
  if (std::isfinite(start.cd0)) x0[polar] = start.cd0;
  if (std::isfinite(start.e)) x0[polar + 1] = start.e;
  for (size_t f = 0; f < m.flights.size(); ++f) {
    auto it = start.mass_by_file.find(m.flights[f].file);
    if (it != start.mass_by_file.end()) x0[m.program.block(m.layout[f].mass_block).offset] = it->second;
  }
  if (start.fix_globals) {
    x0[polar] = start.globals.at("cd0");
    x0[polar + 1] = start.globals.at("e");
    m.program.SetConstant(m.polar_block);
    for (int b : m.SharedEffectBlocks()) {
      const auto it = start.globals.find(m.program.block(b).name);
      if (it == start.globals.end()) continue;
      x0[m.program.block(b).offset] = it->second;
      m.program.SetConstant(b);
    }
  }
  fit::MapOptions mo;
  mo.global_start = global ? fit::GlobalStart::kAuto : fit::GlobalStart::kNever;
  mo.compute_covariance = false;
  const fit::MapResult r = fit::FitMap(m, mo);
  SetFit out;
  FitSummary& s = out.summary;
  s.cd0 = r.cd0;
  s.e = r.e;
  s.cost = r.cost;
  s.converged = r.converged;
  s.lag = lag;
  s.flaps_at_acceleration = HasAlternativeForm(options.effects) && options.effects.config_at_acceleration;
  out.misfits = Misfits(m, r.x.data());
  out.model = model_ptr;
  out.x = r.x;
  s.misfit = Measure(out.misfits, static_cast<int>(m.flights.size()));
  out.flight_mass_kg = r.flight_mass_kg;
  if (!r.flight_mass_kg.empty()) {
    double sum = 0;
    for (double kg : r.flight_mass_kg) sum += kg;
    s.mean_mass_kg = sum / static_cast<double>(r.flight_mass_kg.size());
  }
  out.globals["cd0"] = r.cd0;
  out.globals["e"] = r.e;
  for (int b : m.SharedEffectBlocks()) {
    const double v = r.x[m.program.block(b).offset];
    out.globals[m.program.block(b).name] = v;
    s.parameters[m.program.block(b).name] = v;
  }
  // Per-flight effect parameters, as each effect reports them
  // (Effect::ReportedValues of its first per-flight block): their means and
  // ranges over flights.
  std::map<std::string, std::pair<double, int>> sums;
  auto widen = [&s](const std::string& name, double v) {
    auto [it, fresh] = s.parameter_range.try_emplace(name, v, v);
    if (!fresh) it->second = {std::min(it->second.first, v), std::max(it->second.second, v)};
  };
  for (size_t f = 0; f < m.flights.size(); ++f)
    for (size_t i = 0; i < options.effects.active.size(); ++i) {
      const std::vector<int>& blocks = m.layout[f].effect_blocks[i];
      if (blocks.empty()) continue;
      const model::ParameterBlock& b = m.program.block(blocks.front());
      const model::Effect& e = *options.effects.active[i];
      const std::vector<model::ReportedParameter> reported = e.reported();
      const std::vector<double> values = e.ReportedValues(r.x.data() + b.offset, b.size);
      for (size_t k = 0; k < reported.size() && k < values.size(); ++k) {
        auto& [sum, n] = sums[reported[k].name];
        sum += values[k];
        ++n;
        widen(reported[k].name, values[k]);
      }
    }
  for (const auto& [name, sum_n] : sums) s.parameters[name] = sum_n.first / sum_n.second;
  if (lag_steps != 0) s.parameters["lag_s"] = lag_steps * flights.front().dt_s;
  for (const auto& f : m.flights) out.files.push_back(f.file);
  return out;
}

int PerFlightParameters(const EffectSet& s, const trajectory::FlightSeries& f) {
  int p = 0;
  for (Effect e : s) p += e->added_flight_parameters(f);
  return p;
}

int SharedParameters(const EffectSet& s) {
  int p = 0;
  for (Effect e : s) p += e->added_shared_parameters();
  return p;
}

int AddedParameters(const EffectSet& s, const EffectSet& reference, const std::vector<trajectory::FlightSeries>& flights) {
  int added = SharedParameters(s) - SharedParameters(reference);
  for (const auto& f : flights) added += PerFlightParameters(s, f) - PerFlightParameters(reference, f);
  return added;
}

double PenalisedMisfit(double misfit_per_step, const EffectSet& s, const trajectory::FlightSeries& f) {
  const double n = std::max(1, static_cast<int>(f.size()) - 2);
  return misfit_per_step + PerFlightParameters(s, f) * std::log(n) / n;
}

}  // namespace ste::gap
