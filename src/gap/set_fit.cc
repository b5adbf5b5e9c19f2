#include "ste/gap/set_fit.h"

#include <cmath>

#include "ste/fit/map_fit.h"

namespace ste::gap {

model::ModelOptions WithFormOf(model::ModelOptions options, const FitSummary& fit) {
  options.effects.config_at_acceleration = options.effects.config && fit.flaps_at_acceleration;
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
  s.flaps_at_acceleration = options.effects.config && options.effects.config_at_acceleration;
  out.misfits = Misfits(m, r.x.data());
  out.model = model_ptr;
  out.x = r.x;
  s.misfit = Measure(out.misfits, static_cast<int>(m.flights.size()));
  out.flight_mass_kg = r.flight_mass_kg;
  out.globals["cd0"] = r.cd0;
  out.globals["e"] = r.e;
  for (int b : m.SharedEffectBlocks()) {
    const double v = r.x[m.program.block(b).offset];
    out.globals[m.program.block(b).name] = v;
    s.parameters[m.program.block(b).name] = v;
  }
  // Per-flight effect parameters: their means over flights.
  double dt_sum = 0, w0 = 0, w1 = 0;
  int n_dt = 0, n_w = 0;
  auto widen = [&s](const char* name, double v) {
    auto [it, fresh] = s.parameter_range.try_emplace(name, v, v);
    if (!fresh) it->second = {std::min(it->second.first, v), std::max(it->second.second, v)};
  };
  for (size_t f = 0; f < m.flights.size(); ++f) {
    const model::FlightLayout& lay = m.layout[f];
    if (lay.delta_t_block >= 0) {
      const double v = r.x[m.program.block(lay.delta_t_block).offset];
      dt_sum += v;
      ++n_dt;
      widen("dT_K", v);
    }
    if (lay.wind_block >= 0) {
      const double a = r.x[m.program.block(lay.wind_block).offset];
      const double b = r.x[m.program.block(lay.wind_block).offset + 1];
      w0 += a;
      w1 += b;
      ++n_w;
      widen("wind_sea_level_mps", a);
      widen("wind_10000ft_mps", a + b);
    }
  }
  if (n_dt) s.parameters["dT_K"] = dt_sum / n_dt;
  if (n_w) {
    s.parameters["wind_sea_level_mps"] = w0 / n_w;
    s.parameters["wind_10000ft_mps"] = (w0 + w1) / n_w;  // w(h) = w0 + w1 h / 3048 m
  }
  if (lag_steps != 0) s.parameters["lag_s"] = lag_steps * flights.front().dt_s;
  for (const auto& f : m.flights) out.files.push_back(f.file);
  return out;
}

int PerFlightParameters(const EffectSet& s, const trajectory::FlightSeries& f) {
  int p = 0;
  if (Contains(s, Effect::kWind) && !trajectory::IsAirRelative(f.airspeed_source)) p += 2;
  if (Contains(s, Effect::kTemperature) && f.temperature_obs_K.empty()) p += 1;
  return p;
}

int SharedParameters(const EffectSet& s) {
  return Contains(s, Effect::kDerate) + Contains(s, Effect::kThrust) + Contains(s, Effect::kConfig) + Contains(s, Effect::kFuelBurn) +
         Contains(s, Effect::kCompressibility) + Contains(s, Effect::kLag);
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
