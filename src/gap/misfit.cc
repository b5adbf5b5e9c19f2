#include "ste/gap/misfit.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ste::gap {

std::vector<StepMisfit> Misfits(const model::SteModel& m, const double* x) {
  // Index the misfit entry of each (flight, step): interior steps only.
  std::vector<std::vector<int>> index(m.flights.size());
  std::vector<StepMisfit> out;
  for (size_t f = 0; f < m.flights.size(); ++f) {
    const auto& fs = m.flights[f];
    const auto steps = m.Steps(x, static_cast<int>(f));
    index[f].assign(fs.size(), -1);
    const double span = std::max(1.0, static_cast<double>(fs.size() - 1));
    for (size_t t = 1; t + 1 < fs.size(); ++t) {
      StepMisfit s;
      s.flight = static_cast<int>(f);
      s.step = static_cast<int>(t);
      s.altitude_m = steps[t].h_m;
      s.tas_mps = steps[t].tas_mps;
      s.accel_mps2 = steps[t].accel_mps2;
      s.track_rate_radps = t < fs.track_rate_radps.size() ? fs.track_rate_radps[t] : 0.0;
      if (!std::isfinite(s.track_rate_radps)) s.track_rate_radps = 0.0;
      s.time_fraction = t / span;
      index[f][t] = static_cast<int>(out.size());
      out.push_back(s);
    }
  }
  std::vector<double> r(std::max(1, m.program.max_residuals_per_term()));
  const auto& terms = m.program.terms();
  for (size_t k = 0; k < terms.size(); ++k) {
    const model::ResidualTerm& t = terms[k];
    if (t.flight < 0 || t.step < 0) continue;
    const int at = index[t.flight][t.step];
    if (at < 0) continue;  // end points: observations only, no drag term
    if (t.kind != model::ResidualTerm::kDragCoefficient && t.kind != model::ResidualTerm::kObservation) continue;
    if (!m.program.TermResiduals(static_cast<int>(k), x, r.data())) continue;
    StepMisfit& s = out[at];
    if (t.kind == model::ResidualTerm::kDragCoefficient) {
      s.sq[kDrag] += r[0] * r[0];
      s.r[kDrag] += r[0];
    } else if (t.observes == model::ResidualTerm::kAltitudeAndSpeed) {
      s.sq[kAltitude] += r[0] * r[0];
      s.sq[kSpeed] += r[1] * r[1];
      s.r[kAltitude] += r[0];
      s.r[kSpeed] += r[1];
    } else if (t.observes == model::ResidualTerm::kGroundspeed) {
      s.sq[kSpeed] += r[0] * r[0];  // groundspeed against V + wind
      s.r[kSpeed] += r[0];
    } else if (t.observes == model::ResidualTerm::kVerticalRate) {
      s.sq[kVerticalRate] += r[0] * r[0];
      s.r[kVerticalRate] += r[0];
    }
  }
  return out;
}

GapMeasure Measure(const std::vector<StepMisfit>& misfits, int n_flights) {
  GapMeasure g;
  g.per_flight.assign(n_flights, 0.0);
  std::vector<int> count(n_flights, 0);
  for (const StepMisfit& s : misfits) {
    for (int c = 0; c < kNumChannels; ++c) g.channel[c] += s.sq[c];
    g.per_flight[s.flight] += s.total();
    ++count[s.flight];
  }
  g.steps = static_cast<int>(misfits.size());
  const double n = std::max(1, g.steps);
  for (int c = 0; c < kNumChannels; ++c) {
    g.channel[c] /= n;
    g.per_step += g.channel[c];
  }
  for (int f = 0; f < n_flights; ++f) g.per_flight[f] = count[f] ? g.per_flight[f] / count[f] : NAN;
  return g;
}

std::array<double, kNumChannels> HighFrequencyVariance(const std::vector<StepMisfit>& m, int lag) {
  std::array<double, kNumChannels> sum{};
  int n = 0;
  for (size_t i = lag; i < m.size(); ++i) {
    const StepMisfit& a = m[i - lag];
    if (m[i].flight != a.flight || m[i].step != a.step + lag) continue;
    for (int c = 0; c < kNumChannels; ++c) sum[c] += 0.5 * (m[i].r[c] - a.r[c]) * (m[i].r[c] - a.r[c]);
    ++n;
  }
  for (double& v : sum) v = n ? v / n : NAN;
  return sum;
}

std::pair<double, double> MeanAndStandardError(const std::vector<double>& v) {
  const size_t n = v.size();
  if (n == 0) return {NAN, INFINITY};
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  if (n < 2) return {mean, INFINITY};
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  var /= n - 1;
  return {mean, std::sqrt(var / n)};
}

std::pair<double, double> BlockMean(const std::vector<StepMisfit>& m) {
  const int block = std::clamp(static_cast<int>(m.size()) / 8, 5, 30);
  std::vector<double> blocks;
  double sum = 0;
  int n = 0, prev_flight = -1;
  for (const StepMisfit& s : m) {
    if ((s.flight != prev_flight || n == block) && n > 0) {
      blocks.push_back(sum / n);
      sum = 0;
      n = 0;
    }
    prev_flight = s.flight;
    sum += s.total();
    ++n;
  }
  if (n) blocks.push_back(sum / n);
  return MeanAndStandardError(blocks);
}

}  // namespace ste::gap
