#include "ste/model/effect_registry.h"

#include <stdexcept>

namespace ste::model {

// Each effect's file defines its instance.
namespace effects {
const Effect& WindEffect();
const Effect& TemperatureEffect();
const Effect& DerateEffect();
const Effect& ThrustLevelEffect();
const Effect& BankEffect();
const Effect& ConfigEffect();
const Effect& FuelBurnEffect();
const Effect& LagEffect();
const Effect& CompressibilityEffect();
}  // namespace effects

const std::vector<const Effect*>& Registry() {
  static const std::vector<const Effect*> registry = {
      &effects::WindEffect(),   &effects::TemperatureEffect(), &effects::DerateEffect(),
      &effects::ThrustLevelEffect(), &effects::BankEffect(),   &effects::ConfigEffect(),
      &effects::FuelBurnEffect(), &effects::LagEffect(),       &effects::CompressibilityEffect(),
  };
  return registry;
}

const std::vector<EffectId>& AllEffectIds() {
  static const std::vector<EffectId> ids = [] {
    std::vector<EffectId> v;
    for (size_t i = 0; i < Registry().size(); ++i) v.push_back({static_cast<int>(i)});
    return v;
  }();
  return ids;
}

bool FindEffect(const std::string& name, EffectId* id) {
  for (EffectId e : AllEffectIds())
    if (name == e->name()) {
      *id = e;
      return true;
    }
  return false;
}

const Effect& EffectId::operator*() const {
  if (index < 0 || index >= static_cast<int>(Registry().size()))
    throw std::logic_error("EffectId: not a registered effect");
  return *Registry()[index];
}
const Effect* EffectId::operator->() const { return &**this; }

bool EffectTerms::any() const {
  for (EffectId e : active)
    if (e->extends_the_model()) return true;
  return false;
}

namespace effects {
namespace {
EffectId IdOf(const Effect& e) {
  for (EffectId id : AllEffectIds())
    if (&*id == &e) return id;
  throw std::logic_error("effects: an effect missing from the registry");
}
}  // namespace
EffectId Wind() { return IdOf(WindEffect()); }
EffectId Temperature() { return IdOf(TemperatureEffect()); }
EffectId Derate() { return IdOf(DerateEffect()); }
EffectId Thrust() { return IdOf(ThrustLevelEffect()); }
EffectId Bank() { return IdOf(BankEffect()); }
EffectId Config() { return IdOf(ConfigEffect()); }
EffectId FuelBurn() { return IdOf(FuelBurnEffect()); }
EffectId Lag() { return IdOf(LagEffect()); }
EffectId Compressibility() { return IdOf(CompressibilityEffect()); }
}  // namespace effects

}  // namespace ste::model
