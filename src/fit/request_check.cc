#include "ste/fit/request_check.h"

#include <cmath>
#include <cstdio>

namespace ste::fit {
namespace {

std::string Value(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string Bad(const char* option, double v, const std::string& requirement) {
  return std::string(option) + " " + Value(v) + ": " + requirement;
}

}  // namespace

std::string CheckRequestValues(const FitRequest& req) {
  const trajectory::PreprocessOptions& p = req.preprocess;
  const model::ModelOptions& m = req.model;
  if (!std::isfinite(p.climb_floor_ft)) return Bad("--climb-floor", p.climb_floor_ft, "must be a finite altitude [ft]");
  if (!std::isfinite(p.climb_ceiling_ft))
    return Bad("--climb-ceiling", p.climb_ceiling_ft, "must be a finite altitude [ft]");
  if (!(p.climb_floor_ft < p.climb_ceiling_ft))
    return Bad("--climb-floor", p.climb_floor_ft, "must be below --climb-ceiling " + Value(p.climb_ceiling_ft));
  if (!(p.grid_step_s >= 0) || !std::isfinite(p.grid_step_s))
    return Bad("--grid-step", p.grid_step_s, "must be >= 0 s (0: the median sampling interval)");
  if (!(p.smoothing_window_s > 0) || !std::isfinite(p.smoothing_window_s))
    return Bad("--smoothing-window", p.smoothing_window_s, "must be > 0 s");
  if (!(p.max_clean_lift_coefficient == 0 || (p.max_clean_lift_coefficient >= trajectory::kMinCleanLiftCoefficient &&
                                                p.max_clean_lift_coefficient <= trajectory::kMaxLiftCoefficient)))
    return Bad("--max-clean-cl", p.max_clean_lift_coefficient,
               "must be 0 (keep every grid point) or a lift coefficient within [" +
                   Value(trajectory::kMinCleanLiftCoefficient) + ", " + Value(trajectory::kMaxLiftCoefficient) + "]");
  if (!(m.e_min > 0)) return Bad("--e-min", m.e_min, "must be > 0");
  if (!(m.e_max <= 1.5)) return Bad("--e-max", m.e_max, "must be <= 1.5");
  if (!(m.e_min < m.e_max)) return Bad("--e-min", m.e_min, "must be below --e-max " + Value(m.e_max));
  if (!m.e_prior_flat() && !(m.e_prior_mean >= m.e_min && m.e_prior_mean <= m.e_max))
    return Bad("--e-min", m.e_min, "must, with --e-max " + Value(m.e_max) + ", enclose the mean " +
                                       Value(m.e_prior_mean) + " of the prior of e (give --e-prior MEAN,SD, uniform or paper)");
  if (!m.e_prior_flat() && !(m.e_prior_sd <= 0.5)) return Bad("--e-prior", m.e_prior_sd, "SD must be in (0, 0.5]");
  if (!std::isfinite(m.cd0_prior_mean)) return Bad("--cd0-prior", m.cd0_prior_mean, "must be finite");
  if (!(m.cd0_prior_sd > 0) || !std::isfinite(m.cd0_prior_sd)) return Bad("--cd0-prior-sd", m.cd0_prior_sd, "must be > 0");
  if (!(std::fabs(m.dT_K) <= 40)) return Bad("--dT", m.dT_K, "must be within +-40 K");
  if (m.mass_model == model::MassModel::kTied && !(m.mass_within_sd_kg > 0 && std::isfinite(m.mass_within_sd_kg)))
    return Bad("--mass-within-sd", m.mass_within_sd_kg, "must be > 0 kg with --mass-model tied");
  return "";
}

}  // namespace ste::fit
