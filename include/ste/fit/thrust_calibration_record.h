// A calibration record of the thrust level from a fit of flights with a known
// mass: with the mass observed (a `mass` column), the energy balance separates
// the thrust level from the mass, so the fitted f is evidence about the engine
// (docs/model.md, "Thrust level"). The record has the columns of
// data/thrust_calibration.csv; `ste_fit --write-thrust-calibration` writes it.
#pragma once

#include <optional>
#include <string>

#include "ste/aircraft/thrust_calibration.h"
#include "ste/fit/pipeline.h"
#include "ste/fit/posterior.h"

namespace ste::fit {

// The record of one type's fit (posterior mean and sd of log f when sampled,
// else the MAP and its Laplace sd), or nullopt with *why when the fit cannot
// calibrate: the level was held fixed, or no flight has a recorded mass.
std::optional<aircraft::ThrustCalibration> CalibrationRecord(const TypeFit& fit, const Posterior* posterior,
                                                             std::string* why);

}  // namespace ste::fit
