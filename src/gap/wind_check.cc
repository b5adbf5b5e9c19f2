#include "ste/gap/wind_check.h"

#include <ceres/ceres.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ste/gap/effects.h"
#include "ste/gap/set_fit.h"
#include "ste/model/effect_residuals.h"

namespace ste::gap {
namespace {

constexpr double kWindRefAlt_m = 3048.0;  // w(h) = w0 + w1 h / 3048 m (model::WindSpeedObservation)
// A fitted mean wind whose Laplace sd is above this fraction of the prior sd
// is reported as not identified by the data.
constexpr double kUninformed = 0.5;

// Linear interpolation of a series on a uniform grid at time t (from its t0); NaN outside.
double At(const std::vector<double>& v, double dt, double t) {
  if (v.empty() || !(t >= 0)) return NAN;
  const double pos = t / dt;
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return i + 1 == v.size() && pos == i ? v[i] : NAN;
  const double f = pos - i;
  return v[i] + f * (v[i + 1] - v[i]);
}

}  // namespace

WindCheck CheckWind(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                    size_t index, const trajectory::FlightSeries& view, const model::ModelOptions& base) {
  if (index >= flights.size()) throw std::invalid_argument("CheckWind: no flight " + std::to_string(index));
  const trajectory::FlightSeries& tas = flights[index];
  if (!trajectory::IsAirRelative(tas.airspeed_source))
    throw std::invalid_argument("CheckWind: " + tas.file + " has no TAS column: no measured wind to check against");
  if (trajectory::IsAirRelative(view.airspeed_source))
    throw std::invalid_argument("CheckWind: the groundspeed-only view of " + tas.file + " still uses TAS");
  std::vector<trajectory::FlightSeries> set = flights;
  set[index] = view;
  const SetFit fit = FitSet(ac, set, WithEffects(base, {model::effects::Wind()}), {}, FitStart{}, true);
  const model::SteModel& m = *fit.model;
  const int wb = m.EffectBlockOf(model::effects::Wind(), static_cast<int>(index));
  if (wb < 0) throw std::logic_error("CheckWind: the view has no wind block");
  const int off = m.program.block(wb).offset;
  WindCheck c;
  c.file = tas.file;
  c.w0_mps = fit.x[off];
  c.w1_mps = fit.x[off + 1];
  c.prior_sd_mps = model::effects::Wind()->blocks().front().prior.sd;
  c.cd0 = fit.summary.cd0;
  c.e = fit.summary.e;
  c.converged = fit.summary.converged;
  // Laplace covariance of (w0, w1).
  double cov[4] = {NAN, NAN, NAN, NAN};
  {
    std::vector<double> x = fit.x;
    auto problem = m.program.MakeProblem(x.data());
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.apply_loss_function = false;
    ceres::Covariance covariance(co);
    const double* w = x.data() + off;
    const std::vector<std::pair<const double*, const double*>> blocks = {{w, w}};
    if (covariance.Compute(blocks, problem.get())) {
      covariance.GetCovarianceBlock(w, w, cov);
      c.w0_sd_mps = cov[0] >= 0 ? std::sqrt(cov[0]) : NAN;
      c.w1_sd_mps = cov[3] >= 0 ? std::sqrt(cov[3]) : NAN;
    } else {
      c.note = "the Laplace covariance of the wind could not be computed";
    }
  }
  // Step by step on the view's grid: fitted wind at the latent altitude, measured wind from the TAS flight.
  const auto steps = m.Steps(fit.x.data(), static_cast<int>(index));
  double sum_d = 0, sum_d2 = 0, sum_f = 0, sum_m = 0, sum_m2 = 0, sum_u = 0;
  int n = 0;
  for (size_t t = 0; t < view.size(); ++t) {
    const double at = view.t0_epoch_s + view.time_s[t] - tas.t0_epoch_s;  // time on the TAS flight's grid
    const double gs = At(tas.groundspeed_obs_mps, tas.dt_s, at);
    const double v_air = At(tas.tas_obs_mps, tas.dt_s, at);
    double vs = At(tas.vs_obs_mps, tas.dt_s, at);
    if (!std::isfinite(vs)) vs = At(tas.vs_mps, tas.dt_s, at);
    if (!std::isfinite(gs) || !std::isfinite(v_air) || !std::isfinite(vs)) continue;
    const double measured = std::sqrt(gs * gs + vs * vs) - v_air;
    const double u = steps[t].h_m / kWindRefAlt_m;
    const double fitted = c.w0_mps + c.w1_mps * u;
    sum_d += fitted - measured;
    sum_d2 += (fitted - measured) * (fitted - measured);
    sum_f += fitted;
    sum_m += measured;
    sum_m2 += measured * measured;
    sum_u += u;
    ++n;
  }
  if (n == 0) throw std::invalid_argument("CheckWind: " + tas.file + " and its groundspeed-only view share no time step");
  c.steps = n;
  c.mean_diff_mps = sum_d / n;
  c.rms_diff_mps = std::sqrt(sum_d2 / n);
  c.fitted_mean_mps = sum_f / n;
  c.measured_mean_mps = sum_m / n;
  c.measured_sd_mps = std::sqrt(std::max(0.0, sum_m2 / n - c.measured_mean_mps * c.measured_mean_mps));
  c.zero_wind_rms_mps = std::sqrt(sum_m2 / n);
  const double ubar = sum_u / n;  // the fitted mean is w0 + w1 ubar
  if (std::isfinite(cov[0]))
    c.fitted_mean_sd_mps = std::sqrt(std::max(0.0, cov[0] + 2 * ubar * cov[1] + ubar * ubar * cov[3]));
  if (std::isfinite(c.fitted_mean_sd_mps) && c.fitted_mean_sd_mps > kUninformed * c.prior_sd_mps) {
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "not identified: the fitted mean wind's sd (%.1f m/s) is %.0f %% of the prior's %.0f m/s; without "
                  "airspeed the wind trades off against the flight's mass and C_D0, and the fit stays near the prior",
                  c.fitted_mean_sd_mps, 100 * c.fitted_mean_sd_mps / c.prior_sd_mps, c.prior_sd_mps);
    c.note += (c.note.empty() ? "" : "; ") + std::string(buf);
  }
  return c;
}

}  // namespace ste::gap
