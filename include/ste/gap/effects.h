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

// wind, temperature, derate, thrust, bank, config, fuelburn, lag, compressibility (this order).
const std::vector<Effect>& AllEffects();
const char* ToString(Effect e);
bool FromString(const std::string& name, Effect* e);
// "wind+bank"; "none" for the empty set.
std::string ToString(const EffectSet& s);
// Comma-separated names. @throw std::invalid_argument naming an unknown effect.
EffectSet ParseEffects(const std::string& list);

// The base options with the model terms of `s` switched on (lag has none).
model::ModelOptions WithEffects(const model::ModelOptions& base, const EffectSet& s);
bool Contains(const EffectSet& s, Effect e);

// Effects that trade against each other, and against the masses and C_D0, in
// a climb: ADS-B data may show that one of them is there without telling which.
struct ConfoundedFamily {
  const char* name;
  const char* separated_by;  // the data that would tell the members apart
};
// The family of `e`, or nullptr for an effect with a shape of its own.
const ConfoundedFamily* FamilyOf(Effect e);

// The velocity stream (one ADS-B airborne-velocity message: speed, track and
// reported vertical rate, with the smoothed speed and acceleration) read
// `shift` steps later than altitude: the correction of a velocity stream that
// lags by shift * dt. The result is
// shorter by |shift| steps. @throw std::invalid_argument if fewer than 5 steps remain.
trajectory::FlightSeries ShiftVelocityStream(const trajectory::FlightSeries& f, int shift);

}  // namespace ste::gap
