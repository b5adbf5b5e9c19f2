// One MAP fit of a flight set under the kinematic model extended by effects,
// as the diagnosis, its held-out check and the wind check use it: where the fit
// starts, which global parameters it holds fixed (C_D0, e and the shared effect
// parameters of a training fit, for withheld flights), the misfit per step of
// the result and its parameters by name.
//
//   gap::FitStart st;                       // defaults: prior start, everything free
//   gap::SetFit f = gap::FitSet(ac, flights, gap::WithEffects(base, {model::effects::Config()}), {}, st, true);
//   f.summary.misfit.per_step; f.globals.at("flap_dcd0");
#pragma once

#include <map>
#include <utility>
#include <memory>
#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/gap/effects.h"
#include "ste/gap/misfit.h"
#include "ste/model/model_options.h"
#include "ste/model/ste_model.h"
#include "ste/trajectory/flight.h"

namespace ste::gap {

struct FitSummary {
  double cd0 = 0, e = 0, cost = 0;
  double mean_mass_kg = NAN;  // the flights' fitted masses, averaged (NaN: none fitted)
  GapMeasure misfit;
  std::map<std::string, double> parameters;      // fitted effect parameters (shared; per-flight means)
  std::map<std::string, double> parameter_sd;    // their Laplace sd where available
  // Per-flight parameters (dT_K, wind_*): their smallest and largest value over the flights.
  std::map<std::string, std::pair<double, double>> parameter_range;
  StreamShift lag;  // the lag correction the fit was made with (0 steps: none)
  bool flaps_at_acceleration = false;  // config: retraction where each flight accelerates (model_options.h)
  bool converged = false;
};

// Where a fit starts and what it holds fixed.
struct FitStart {
  double cd0 = NAN, e = NAN;                   // NaN: the model's own start
  std::map<std::string, double> mass_by_file;  // initial mass per flight file
  // Globals held fixed (withheld flights): "cd0", "e" and the values of the
  // model's shared effect blocks by name (SteModel::SharedEffectBlocks); a
  // block without a value starts free. Other keys are ignored.
  bool fix_globals = false;
  std::map<std::string, double> globals;
  // A MAP point to start from, matched by block name (same flights, no shift),
  // so that a model extended by an effect starts where the base model ended.
  const model::SteModel* from = nullptr;
  const std::vector<double>* from_x = nullptr;
};

struct SetFit {
  FitSummary summary;
  std::vector<StepMisfit> misfits;
  std::shared_ptr<model::SteModel> model;  // the fitted model and its MAP point
  std::vector<double> x;
  std::vector<double> flight_mass_kg;  // mean over each flight's window
  std::map<std::string, double> globals;  // "cd0", "e" and the shared effect parameters
  std::vector<std::string> files;
};

// `options` with the effect forms a fit was made with (the config effect's
// retraction rule), so that held-out fits use the form the full fit chose.
model::ModelOptions WithFormOf(model::ModelOptions options, const FitSummary& fit);

// Fits `flights` (one stream shifted by `lag`, ShiftStream) under `options`.
// global: allow the NLopt global start. @throw std::out_of_range if
// fix_globals is set and a needed global is missing.
SetFit FitSet(const aircraft::AircraftSpec& ac, std::vector<trajectory::FlightSeries> flights,
              const model::ModelOptions& options, StreamShift lag, const FitStart& start, bool global);

// Parameters each flight fits on its own under an effect set (each carries a
// BIC penalty log(n)/n when the flight is held out).
int PerFlightParameters(const EffectSet& s, const trajectory::FlightSeries& f);
// Parameters the flights of a set share under an effect set.
int SharedParameters(const EffectSet& s);
// Parameters `s` adds to `reference` over `flights` (shared and per flight).
int AddedParameters(const EffectSet& s, const EffectSet& reference, const std::vector<trajectory::FlightSeries>& flights);
// The penalised misfit per step of one withheld flight: its misfit plus
// PerFlightParameters * log(n) / n (n = steps - 2).
double PenalisedMisfit(double misfit_per_step, const EffectSet& s, const trajectory::FlightSeries& f);

}  // namespace ste::gap
