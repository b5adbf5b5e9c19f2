// Which candidate unmodelled effects a model carries (ModelOptions::effects).
// An effect is named by its place in the registry (model/effects/registry.h),
// so sets of effects order and compare the same way in every run.
#pragma once

#include <algorithm>
#include <vector>

namespace ste::model {

class Effect;

// A handle on one registered effect (model/effect.h): its index in Registry().
struct EffectId {
  int index = -1;
  const Effect& operator*() const;
  const Effect* operator->() const;
  friend bool operator==(EffectId a, EffectId b) { return a.index == b.index; }
  friend bool operator!=(EffectId a, EffectId b) { return a.index != b.index; }
  friend bool operator<(EffectId a, EffectId b) { return a.index < b.index; }
};

// The effects switched on in a model, kept in registry order (the order in
// which their blocks and step slots are laid out), and the options of the
// config effect's form.
struct EffectTerms {
  std::vector<EffectId> active;
  double config_alt_m = 1219.2;  // 4,000 ft: where the config effect's flaps retract
  // The effects' alternative form (Effect::has_alternative_form): for the
  // config effect, the flaps retract where each flight's first sustained
  // acceleration starts below 6,000 ft (FlapRetractionAltitude), at
  // config_alt_m for a flight without one; false: at config_alt_m for every flight.
  bool config_at_acceleration = false;

  bool Has(EffectId e) const { return std::find(active.begin(), active.end(), e) != active.end(); }
  void Add(EffectId e) {
    if (Has(e)) return;
    active.insert(std::upper_bound(active.begin(), active.end(), e), e);
  }
  // Whether any active effect extends the kinematic step or adds blocks or
  // terms (Effect::extends_the_model): the model then uses the effect residual.
  bool any() const;
};

}  // namespace ste::model
