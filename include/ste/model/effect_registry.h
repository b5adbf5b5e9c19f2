// The explicit registry of candidate effects (model/effect.h): their order is
// the order of --help, of gap.json's candidates and of the model's blocks.
// Adding an effect: its file under src/model/effects/, one line here and one
// in src/model/effects/registry.cc (docs/developers.md, "Adding a candidate effect").
#pragma once

#include <string>
#include <vector>

#include "ste/model/effect.h"

namespace ste::model {

// Every registered effect, in registry order (EffectId::index).
const std::vector<const Effect*>& Registry();
// Their handles, in the same order.
const std::vector<EffectId>& AllEffectIds();
// The effect of that vocabulary name; false if none has it.
bool FindEffect(const std::string& name, EffectId* id);

// Handles of the registered effects, for code and tests that name one.
namespace effects {
EffectId Wind();
EffectId Temperature();
EffectId Derate();
EffectId Thrust();
EffectId Bank();
EffectId Config();
EffectId FuelBurn();
EffectId Lag();
EffectId Compressibility();
}  // namespace effects

}  // namespace ste::model
