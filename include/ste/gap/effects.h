// The vocabulary of candidate unmodelled effects of the sim-to-real diagnosis,
// and how each one extends the kinematic STE model: a model term
// (model::EffectTerms) or, for a time lag, a shift of one data stream.
//
//   gap::EffectSet s = {gap::Effect::kWind};
//   model::ModelOptions o = gap::WithEffects(base, s);
#pragma once

#include <string>
#include <vector>

#include "ste/model/model_options.h"
#include "ste/trajectory/flight.h"

namespace ste::gap {

enum class Effect { kWind, kTemperature, kDerate, kThrust, kBank, kConfig, kFuelBurn, kLag, kCompressibility };
using EffectSet = std::vector<Effect>;

// Effects that trade against each other, and against the masses and C_D0, in
// a climb: ADS-B data may show that one of them is there without telling which.
struct ConfoundedFamily {
  const char* name;
  const char* separated_by;  // the data that would tell the members apart
};

// A parameter an effect adds, as it appears in FitSummary::parameters, with
// the prior its fitted value is judged against (the model's table,
// model/effect_priors.h): Normal(mean, sd); for the thrust level log f ~
// Normal(log f_base, sd) about the base model's level; none for a lag, a
// shift found by search that the plausibility check bounds.
struct EffectParameter {
  const char* name;
  enum Prior { kNormal, kLogAboutBaseLevel, kNoPrior } prior;
  double mean, sd;
};

// Everything the diagnosis and its outputs say about one effect, in one row.
struct EffectInfo {
  Effect effect;
  const char* name;     // the vocabulary name (--effects, gap.json)
  const char* summary;  // one line for --help and the docs
  std::vector<EffectParameter> parameters;
  const ConfoundedFamily* family;  // nullptr: a shape of its own
};
// The effects in their order (wind, temperature, derate, thrust, bank,
// config, fuelburn, lag, compressibility); AllEffects, ToString, FromString,
// FamilyOf, PriorDistance and EffectVocabulary read it.
const std::vector<EffectInfo>& EffectTable();
const EffectInfo& Info(Effect e);
// "name: summary" per effect, one per line, for --help.
std::string EffectVocabulary();

// wind, temperature, derate, thrust, bank, config, fuelburn, lag, compressibility (this order).
const std::vector<Effect>& AllEffects();
const char* ToString(Effect e);
bool FromString(const std::string& name, Effect* e);
// "wind+bank"; "none" for the empty set; `separator` between the names.
std::string ToString(const EffectSet& s, const char* separator = "+");
// Comma-separated names. @throw std::invalid_argument naming an unknown effect.
EffectSet ParseEffects(const std::string& list);

// The base options with the model terms of `s` switched on (lag has none).
model::ModelOptions WithEffects(const model::ModelOptions& base, const EffectSet& s);
bool Contains(const EffectSet& s, Effect e);

// How many prior sd the fitted value of an effect parameter (a key of
// FitSummary::parameters) lies from its prior mean (EffectParameter): the wind
// at 10,000 ft is w0 + w1, whose prior sd is sqrt(2) that of each; NaN for
// `lag_s`. @throw std::invalid_argument for a name no effect has.
double PriorDistance(const std::string& parameter, double value, const model::ModelOptions& base);

// The family of `e`, or nullptr for an effect with a shape of its own.
const ConfoundedFamily* FamilyOf(Effect e);

// Which observations a time lag delays against the others. ADS-B carries
// altitude in the position message and groundspeed, track and vertical rate
// in the airborne-velocity message; receivers and trackers also smooth or
// resample either, so a lag may sit between the messages or between the
// speed and the rest.
enum class LagStream {
  kVelocityMessage,  // groundspeed, track and vertical rate against altitude
  kGroundspeed,      // groundspeed and track against altitude and vertical rate
};
const std::vector<LagStream>& AllLagStreams();
// "velocity message", "groundspeed".
const char* ToString(LagStream s);

// A lag correction: `steps` steps of `stream`.
struct StreamShift {
  int steps = 0;
  LagStream stream = LagStream::kVelocityMessage;
};

// The flight with `s.stream` (and the smoothed speed and acceleration that
// follow from the groundspeed) read s.steps steps later than the other
// observations: the correction of a stream that lags by steps * dt. The result
// is shorter by |steps| steps. @throw std::invalid_argument if fewer than 5
// steps remain.
trajectory::FlightSeries ShiftStream(const trajectory::FlightSeries& f, StreamShift s);

}  // namespace ste::gap
