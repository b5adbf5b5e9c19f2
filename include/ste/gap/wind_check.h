// The wind diagnosis checked against measured airspeed: for a flight that
// carries true airspeed, the wind effect is fitted on its groundspeed-only
// view (the same rows preprocessed without the TAS column, as ADS-B alone
// gives them) together with the other flights of its type, and the fitted
// along-path wind w(h) = w0 + w1 h / 3048 m is compared step by step with the
// wind the data measure:
//   w_measured = sqrt(gs^2 + vs^2) - TAS
// (path groundspeed minus true airspeed; the model's speed observation is the
// path groundspeed V + w, see model::WindSpeedObservation).
//
//   gap::WindCheck c = gap::CheckWind(ac, flights, i, groundspeed_view, base);
//   c.mean_diff_mps, c.rms_diff_mps   // fitted - measured
#pragma once

#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/model_options.h"
#include "ste/trajectory/flight.h"

namespace ste::gap {

struct WindCheck {
  std::string file;
  int steps = 0;                          // steps compared (both views, finite values)
  double w0_mps = 0, w1_mps = 0;          // fitted w(h) = w0 + w1 h / 3048 m
  double w0_sd_mps = NAN, w1_sd_mps = NAN;  // their Laplace sd
  double fitted_mean_mps = 0;             // fitted wind averaged over the compared steps
  double fitted_mean_sd_mps = NAN;        // its Laplace sd
  double measured_mean_mps = 0;           // measured wind averaged over the same steps
  double measured_sd_mps = 0;             // its spread over the steps
  double mean_diff_mps = 0;               // mean of fitted - measured
  double rms_diff_mps = 0;                // RMS of fitted - measured
  double zero_wind_rms_mps = 0;           // RMS of the measured wind: the error of assuming no wind
  double prior_sd_mps = 0;                // of w0 and w1
  double cd0 = 0, e = 0;                  // polar of the groundspeed-only fit
  bool converged = false;
  std::string note;  // "not identified: ..." when fitted_mean_sd_mps > 0.5 prior_sd_mps
};

// flights: the type's flights as diagnosed; flights[index] has airspeed_source
// "tas"; groundspeed_view: the same rows preprocessed without TAS
// (airspeed_source "groundspeed"). The wind is fitted on flights with
// flights[index] replaced by the view (C_D0, e, masses and every flight's
// wind free). @throw std::invalid_argument if flights[index] has no TAS, the
// view has TAS, or the two share no time step.
WindCheck CheckWind(const aircraft::AircraftSpec& ac, const std::vector<trajectory::FlightSeries>& flights,
                    size_t index, const trajectory::FlightSeries& groundspeed_view, const model::ModelOptions& base);

}  // namespace ste::gap
