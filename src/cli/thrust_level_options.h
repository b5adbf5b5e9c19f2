// --thrust-calibration FILE|none and --thrust-factor-prior MEAN,SD, the same on
// ste_fit and ste_gap: where each type's thrust level f (T = f T_max) comes from
// (fit::FitRequest::thrust_source, docs/model.md "Thrust level").
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "ste/aircraft/thrust_calibration.h"
#include "ste/fit/pipeline.h"
#include "internal/text.h"

namespace ste::cli {

struct ThrustLevelCli {
  std::string calibration;  // empty: the built-in table
  std::string prior;        // "MEAN,SD"
  bool sample = false;      // sample f with the calibration's sd
  // A user's table, read by ApplyThrustLevelOptions; the run that points to it shares it.
  std::shared_ptr<const aircraft::ThrustCalibrationTable> table;
};

// A whole string as a finite number.
inline bool ParseFiniteNumber(const std::string& text, double* out) {
  const std::string s = internal::Trim(text);
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

inline void AddThrustLevelOptions(CLI::App& app, ThrustLevelCli* t) {
  app.add_option("--thrust-calibration", t->calibration,
                 "Thrust level of each type: a calibration CSV with the columns of data/thrust_calibration.csv "
                 "(default: the built-in table), or none for the uncalibrated maximum-climb thrust (f = 1, the "
                 "physics of ste_sim)");
  app.add_option("--thrust-factor-prior", t->prior,
                 "MEAN,SD: the thrust level f ~ LogNormal(log MEAN, SD) for every type instead of the calibration "
                 "(SD is the sd of log f, about the relative sd; SD 0 holds f at MEAN)");
  app.add_flag("--sample-thrust-factor", t->sample,
               "Fit and sample f with the calibration's sd of log f as its prior (default: f held at the "
               "calibrated factor; climbs alone do not identify it, see docs/model.md)");
}

// Sets req's thrust source. False with *why (a usage error) on bad values;
// a calibration file that cannot be read throws io::DataError / io::InputError.
inline bool ApplyThrustLevelOptions(ThrustLevelCli& t, fit::FitRequest* req, std::string* why) {
  if (!t.prior.empty() && !t.calibration.empty()) {
    *why = "--thrust-factor-prior and --thrust-calibration exclude each other";
    return false;
  }
  if (!t.prior.empty()) {
    if (t.sample) {
      *why = "--sample-thrust-factor and --thrust-factor-prior exclude each other (a prior SD > 0 samples f)";
      return false;
    }
    const auto parts = internal::Split(t.prior, ',');
    double mean = NAN, sd = NAN;
    if (parts.size() != 2 || !ParseFiniteNumber(parts[0], &mean) ||
        !ParseFiniteNumber(parts[1], &sd) || !(mean >= 0.5 && mean <= 2.0) ||
        !(sd >= 0 && sd <= 1)) {
      *why = "--thrust-factor-prior " + t.prior + ": expected MEAN,SD with MEAN in [0.5, 2] and SD in [0, 1]";
      return false;
    }
    req->thrust_source = fit::FitRequest::ThrustSource::kPrior;
    req->thrust_factor_prior.mean = mean;
    req->thrust_factor_prior.log_sd = sd;
    return true;
  }
  if (t.calibration == "none") {
    if (t.sample) {
      *why = "--sample-thrust-factor needs a calibration (not --thrust-calibration none)";
      return false;
    }
    req->thrust_source = fit::FitRequest::ThrustSource::kNone;
    return true;
  }
  req->thrust_source = fit::FitRequest::ThrustSource::kCalibration;
  req->sample_calibrated_level = t.sample;
  if (!t.calibration.empty()) {
    t.table = std::make_shared<const aircraft::ThrustCalibrationTable>(
        aircraft::ThrustCalibrationTable::FromFile(t.calibration));
    req->thrust_calibration = t.table.get();
  }
  return true;
}

}  // namespace ste::cli
