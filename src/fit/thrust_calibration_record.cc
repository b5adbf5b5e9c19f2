#include "ste/fit/thrust_calibration_record.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <set>

#include "ste/physics/atmosphere.h"
#include "ste/units.h"

namespace ste::fit {
namespace {

std::string Band(double lo, double hi, double step) {
  if (!(lo <= hi)) return "";
  const long a = std::lround(std::floor(lo / step) * step), b = std::lround(std::ceil(hi / step) * step);
  return std::to_string(a) + "-" + std::to_string(b);
}

std::string Date(double epoch_s) {
  const std::time_t t = static_cast<std::time_t>(epoch_s);
  std::tm tm{};
  if (!gmtime_r(&t, &tm)) return "";
  char buf[16];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", &tm);
  return buf;
}

}  // namespace

std::optional<aircraft::ThrustCalibration> CalibrationRecord(const TypeFit& fit, const Posterior* post,
                                                             std::string* why) {
  const model::SteModel& m = fit.model;
  if (m.thrust_level_block < 0) {
    *why = "the thrust level was held fixed (give it a prior with --thrust-factor-prior MEAN,SD, SD > 0)";
    return std::nullopt;
  }
  int known = 0;
  double h_lo = INFINITY, h_hi = -INFINITY, cas_lo = INFINITY, cas_hi = -INFINITY;
  std::set<std::string> dates, files;
  for (int f = 0; f < static_cast<int>(m.flights.size()); ++f) {
    if (!std::isfinite(model::RecordedStartMass(m, f))) continue;
    ++known;
    const trajectory::FlightSeries& s = m.flights[f];
    for (size_t t = 0; t < s.size(); ++t) {
      h_lo = std::min(h_lo, s.altitude_m[t]);
      h_hi = std::max(h_hi, s.altitude_m[t]);
      const double cas = physics::TasToCas<physics::IsaAtmosphere>(s.tas_mps[t], s.altitude_m[t], m.options.dT_K);
      cas_lo = std::min(cas_lo, cas);
      cas_hi = std::max(cas_hi, cas);
    }
    dates.insert(Date(s.t0_epoch_s));
    const size_t slash = s.file.find_last_of('/');
    files.insert(slash == std::string::npos ? s.file : s.file.substr(slash + 1));
  }
  if (known == 0) {
    *why = "no flight of type " + fit.typecode + " has a recorded mass (a mass column): the thrust level "
           "cannot be told from the mass";
    return std::nullopt;
  }
  aircraft::ThrustCalibration r;
  r.engine = m.aircraft.engine.name;
  const bool sampled = post && post->has_thrust_factor && std::isfinite(post->thrust_factor.mean);
  if (sampled) {
    r.factor = post->thrust_factor.mean;
    r.log_sd = post->thrust_factor.sd / post->thrust_factor.mean;  // sd of log f to first order
  } else {
    r.factor = fit.map.thrust_factor;
    r.log_sd = fit.map.laplace.thrust_factor_sd / fit.map.thrust_factor;
  }
  r.flights = known;
  r.types = fit.typecode;
  r.altitude_band_ft = Band(h_lo / units::kFoot_m, h_hi / units::kFoot_m, 500);
  r.speed_band_kt = Band(cas_lo / units::kKnot_mps, cas_hi / units::kKnot_mps, 10);
  for (const auto& d : dates) r.data_date += (r.data_date.empty() ? "" : " ") + d;
  const model::ThrustLevel& prior = m.options.thrust_level;
  r.method = std::string("ste_fit ") + (sampled ? "posterior" : "MAP") + " of f with the recorded mass observed (sd " +
             std::to_string(m.options.recorded_mass_rel_sd) + " relative), f prior LogNormal(log " +
             std::to_string(prior.mean) + ", " + std::to_string(prior.log_sd) + ")";
  for (const auto& f : files) r.source += (r.source.empty() ? "" : " ") + f;
  return r;
}

}  // namespace ste::fit
