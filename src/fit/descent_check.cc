#include "ste/fit/descent_check.h"

#include <cmath>
#include <cstdio>

#include "ste/io/trajectory_csv.h"

namespace ste::fit {

std::vector<DescentCut> FindUnexplainedDrag(const model::SteModel& m, const std::vector<double>& x,
                                            const DescentCheckOptions& options) {
  std::vector<DescentCut> out;
  const double sigma = m.options.sigma_cd;
  for (int f = 0; f < static_cast<int>(m.flights.size()); ++f) {
    if (model::RegimeOf(m.flights[f]) != model::ThrustRegime::kIdle) continue;
    const trajectory::FlightSeries& s = m.flights[f];
    const std::vector<model::StepRecord> steps = m.Steps(x.data(), f);
    // Runs of steps whose residual exceeds the threshold; a run is kept when
    // it lasts min_run_s (steps without a drag term end a run).
    size_t t = 0;
    while (t < steps.size()) {
      if (!(steps[t].has_drag_term && steps[t].delta_cd > options.threshold_sigma * sigma)) {
        ++t;
        continue;
      }
      size_t e = t;
      double sum = 0;
      while (e < steps.size() && steps[e].has_drag_term && steps[e].delta_cd > options.threshold_sigma * sigma)
        sum += steps[e++].delta_cd;
      const double duration = (e - t) * s.dt_s;
      if (duration >= options.min_run_s)
        out.push_back({f, s.t0_epoch_s + s.time_s[t], s.t0_epoch_s + s.time_s[e - 1], static_cast<int>(e - t),
                       sum / (e - t)});
      t = e;
    }
  }
  return out;
}

DescentCheck CheckDescents(model::SteModel* model, MapResult* map, const MapOptions& map_options,
                           const DescentCheckOptions& options) {
  DescentCheck check;
  if (!model->has_idle_descent() || map->x.empty()) return check;
  check.cuts = FindUnexplainedDrag(*model, map->x, options);
  if (check.cuts.empty()) return check;
  std::vector<trajectory::FlightSeries> series = model->flights;
  for (const DescentCut& c : check.cuts) {
    trajectory::FlightSeries& s = series[c.series];
    s.energy_excluded.resize(s.size(), 0);
    for (size_t t = 0; t < s.size(); ++t) {
      const double at = s.t0_epoch_s + s.time_s[t];
      if (at >= c.start_s && at <= c.end_s) s.energy_excluded[t] = 1;
    }
    char length[48], excess[32];
    std::snprintf(length, sizeof length, "%.0f s (%d steps)", c.end_s - c.start_s + s.dt_s, c.steps);
    std::snprintf(excess, sizeof excess, "%.4f", c.mean_excess_cd);
    s.warnings.push_back(std::string(length) + " of the descent from " + io::FormatTimestamp(c.start_s) + " to " +
                         io::FormatTimestamp(c.end_s) + " left out of the energy balance: drag the clean polar at "
                         "idle thrust cannot explain (speed brakes, flaps or gear), Delta C_D " + excess +
                         " on average");
  }
  model::SteModel rebuilt = model::BuildSteModel(model->aircraft, std::move(series), model->options);
  // The same blocks in the same order: start from the first MAP point.
  if (rebuilt.program.num_parameters() == static_cast<int>(map->x.size())) rebuilt.program.mutable_initial() = map->x;
  *model = std::move(rebuilt);
  *map = FitMap(*model, map_options);
  check.refitted = true;
  return check;
}

}  // namespace ste::fit
