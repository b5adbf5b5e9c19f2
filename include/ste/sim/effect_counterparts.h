// The simulator's counterparts of the candidate effects (model/effect_registry.h),
// keyed by the same names. Their physics is the simulator's own, written
// independently of the estimator's plug-ins (Model::Evaluate reads
// sim::Effects), so that recovery and blind tests are not self-referential;
// this table says how `ste_sim --effect name=value,key=value` sets one, when
// it is on, and how the blind study (gap/validate.h) draws its magnitude.
//
//   const sim::EffectCounterpart* c = sim::FindEffectCounterpart("bank");
//   c->set(25.0, &effects);  // 25 deg of bank
#pragma once

#include <random>
#include <string>
#include <vector>

#include "ste/sim/simulator.h"

namespace ste::sim {

// One key=value option of an effect: a number for set_number, or a word that
// `parse` reads into *e (false with *why).
struct EffectCounterpartOption {
  const char* key;
  void (*set_number)(double value, Effects* e);
  bool (*parse)(const std::string& value, Effects* e, std::string* why) = nullptr;
  // Sets the option from its text. @return false with *why on a bad value.
  bool Set(const std::string& value, Effects* e, std::string* why) const;
};

// A magnitude the blind study draws and its description ("12 kt at 10000 ft").
// `u` draws uniform [0, 1) numbers; `sign` is -1 or +1, drawn first for every effect.
using UniformDraw = std::uniform_real_distribution<double>;

struct EffectCounterpart {
  const char* name;
  void (*set)(double magnitude, Effects* e);  // the --effect value, in the unit of docs/ste_sim.md
  bool (*active)(const Effects& e);
  std::vector<EffectCounterpartOption> options;
  std::string (*draw)(std::mt19937_64& rng, UniformDraw& u, double sign, Effects* e);
};

// wind, temperature, derate, thrust, bank, config, fuelburn, lag (this order).
const std::vector<EffectCounterpart>& EffectCounterparts();
// nullptr for a name the simulator has no counterpart of.
const EffectCounterpart* FindEffectCounterpart(const std::string& name);

// Draws a magnitude of the named effect into *e (the blind study's sets) and
// returns its description; "none" for a name without a counterpart (no effect).
std::string DrawEffectMagnitude(const std::string& name, std::mt19937_64& rng, Effects* e);

}  // namespace ste::sim
