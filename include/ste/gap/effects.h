// The vocabulary of candidate unmodelled effects of the sim-to-real diagnosis:
// the effects of the model's registry (model/effect_registry.h), each a
// plug-in of the kinematic STE model or, for a time lag, a shift of one data
// stream. Everything said here of an effect is read from its plug-in.
//
//   gap::EffectSet s = {model::effects::Wind()};
//   model::ModelOptions o = gap::WithEffects(base, s);
#pragma once

#include <string>
#include <vector>

#include "ste/model/effect_registry.h"
#include "ste/model/model_options.h"
#include "ste/trajectory/flight.h"

namespace ste::gap {

using Effect = model::EffectId;
using EffectSet = std::vector<Effect>;
using model::ConfoundedFamily;

// "name: summary" per effect, one per line, for --help.
std::string EffectVocabulary();

// Every registered effect, in registry order (wind, temperature, derate,
// thrust, bank, config, fuelburn, lag, compressibility).
const std::vector<Effect>& AllEffects();
const char* ToString(Effect e);
bool FromString(const std::string& name, Effect* e);
// "wind+bank"; "none" for the empty set; `separator` between the names.
std::string ToString(const EffectSet& s, const char* separator = "+");
// Comma-separated names. @throw std::invalid_argument naming an unknown effect.
EffectSet ParseEffects(const std::string& list);

// The base options with the model terms of `s` switched on (a lag has none).
model::ModelOptions WithEffects(const model::ModelOptions& base, const EffectSet& s);
bool Contains(const EffectSet& s, Effect e);
// Whether `s` holds a shift of the data (Effect::is_data_shift: the lag), and
// an effect with two forms to profile over (Effect::has_alternative_form).
bool HasDataShift(const EffectSet& s);
bool HasAlternativeForm(const EffectSet& s);

// How many prior sd the fitted value of an effect parameter (a key of
// FitSummary::parameters) lies from its prior mean (model::ReportedParameter):
// NaN for a parameter without a prior (`lag_s`). @throw std::invalid_argument
// for a name no effect reports.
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
