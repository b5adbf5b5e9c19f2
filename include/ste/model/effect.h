// A candidate unmodelled effect of the sim-to-real diagnosis (ste_gap) as a
// self-describing plug-in of the kinematic STE model. Each effect is one file
// under src/model/effects/ and one line of the registry
// (model/effects/registry.h). It declares its name, a one-line summary, its
// parameters in one table (blocks with their priors and bounds, and what the
// diagnosis reports of them), to which flights it applies, and up to four
// hooks:
//   - the thrust level of the model (AdjustThrustLevel: the `thrust` effect);
//   - a step's data (PrepareStep: a load factor from the track rate, the fuel burn);
//   - the step itself (ModifyStep: a thrust factor, an ISA deviation, a fuel
//     factor; ShiftCd0: the C_D0 of a flap setting or of wave drag);
//   - the observation of the speed (SpeedObservation: a wind).
// The model builder, SteModel::Steps, ste_gap's candidates, priors, reports
// and --help all read these, so adding an effect touches no other file.
//
//   class MyEffect : public model::EffectWithStep<MyEffect> { ... };
//   const model::Effect& MyEffectInstance() { static const MyEffect e; return e; }
#pragma once

#include <ceres/ceres.h>
#include <ceres/jet.h>

#include <string>
#include <vector>

#include "ste/model/effect_id.h"
#include "ste/model/effect_priors.h"
#include "ste/model/model_options.h"
#include "ste/model/step.h"
#include "ste/trajectory/flight.h"

namespace ste::model {

// The autodiff scalar of the effect residual (KinematicEffectDragResidual's
// DynamicAutoDiffCostFunction stride).
using EffectJet = ceres::Jet<double, 16>;

// A parameter block an effect adds: one per model (shared by the flights of a
// type) or one per flight it applies to; `size` elements, each with the prior
// Normal(prior.mean, prior.sd) within [prior.lower, prior.upper]. Named
// prior.name (shared) or prior.name.<flight> (per flight).
struct EffectBlock {
  EffectPrior prior;
  bool per_flight = false;
  int size = 1;
  bool in_step = true;  // false: read by the effect's own terms only (the wind's speed observation)
};

// A value the diagnosis reports for an effect (a key of gap::FitSummary::
// parameters), the prior its fitted value is judged against, and the range of
// values a transport aircraft in a climb below 10,000 ft can have: a fit
// outside it is the effect absorbing something else (gap/plausibility.h).
// The prior is Normal(mean, sd); for the thrust level log f ~ Normal(log
// f_base, sd) about the base model's level; none for a lag (a shift found by
// search, bounded by the plausible range alone).
struct ReportedParameter {
  const char* name;
  enum Prior { kNormal, kLogAboutBaseLevel, kNoPrior } prior;
  double mean, sd;
  double plausible_low, plausible_high;
  const char* plausible_why;  // what the range stands for
};

// Effects that trade against each other, and against the masses and C_D0, in
// a climb: ADS-B data may show that one of them is there without telling which.
struct ConfoundedFamily {
  const char* name;
  const char* separated_by;  // the data that would tell the members apart
};
// A lower thrust (derate, thrust level), a warmer day (less thrust, thinner
// air) and a burning mass all change the excess power smoothly over a climb,
// as a heavier aircraft or a higher C_D0 does.
extern const ConfoundedFamily kThrustAndMassFamily;

// The blocks of one effect at one step, in the order of Effect::blocks() (its
// per-flight blocks only where it applies to the flight).
template <typename T>
using EffectParameters = T const* const*;

// The data a step's PrepareStep hook reads.
struct StepInput {
  const trajectory::FlightSeries& flight;
  size_t t;
  double burned_icao_kg;  // the ICAO-flow fuel burned since the first step (FuelBurned at the level's mean)
};

class Effect {
 public:
  virtual ~Effect() = default;

  // --- What it is --------------------------------------------------------
  virtual const char* name() const = 0;     // the vocabulary name (--effects, gap.json)
  virtual const char* summary() const = 0;  // one line for --help and the docs
  virtual std::vector<EffectBlock> blocks() const { return {}; }
  virtual std::vector<ReportedParameter> reported() const { return {}; }
  // The values of reported() from the fitted elements of its first per-flight
  // block (size elements): the elements themselves by default.
  virtual std::vector<double> ReportedValues(const double* block, int size) const {
    return std::vector<double>(block, block + size);
  }
  virtual const ConfoundedFamily* family() const { return nullptr; }  // nullptr: a shape of its own
  // The parameters it adds shared by the flights (the diagnosis's count for
  // its likelihood-ratio bound): its shared blocks' elements by default; an
  // effect that widens a base parameter or searches a shift counts that one.
  virtual int added_shared_parameters() const {
    int n = 0;
    for (const EffectBlock& b : blocks()) n += b.per_flight ? 0 : b.size;
    return n;
  }
  // The same per flight, for a flight it applies to.
  int added_flight_parameters(const trajectory::FlightSeries& f) const {
    int n = 0;
    if (AppliesTo(f))
      for (const EffectBlock& b : blocks()) n += b.per_flight ? b.size : 0;
    return n;
  }

  // --- Where it applies --------------------------------------------------
  // Whether the effect applies to a flight (its per-flight blocks and step
  // hooks); the reason when it applies to none of a set's flights.
  virtual bool AppliesTo(const trajectory::FlightSeries&) const { return true; }
  virtual std::string WhyNotApplicable() const { return ""; }
  // Why its fitted value is not identified from ADS-B data ("" if it is).
  virtual std::string NotIdentifiable() const { return ""; }
  // Why it leaves no mark in a set, e.g. no turns for a load factor ("" if it could).
  virtual std::string NoMarkPossible(const std::vector<trajectory::FlightSeries>&) const { return ""; }
  // What it trades against when it leaves no mark, as " (...)" or "".
  virtual std::string NoMarkReason() const { return ""; }

  // --- How the diagnosis fits it ------------------------------------------
  // A shift of the data found by search, not a model term (the lag).
  virtual bool is_data_shift() const { return false; }
  // Two forms of the effect the diagnosis profiles over
  // (EffectTerms::config_at_acceleration), and the note that names the one taken.
  virtual bool has_alternative_form() const { return false; }
  virtual std::string FormNote(bool /*alternative*/) const { return ""; }
  // False for an effect that only adjusts the base model (a thrust level) or
  // the data (a lag): the model then needs no effect residual.
  virtual bool extends_the_model() const { return true; }

  // --- Hooks ------------------------------------------------------------------
  virtual void AdjustThrustLevel(ThrustLevel*) const {}
  // Constants of a flight its step hooks read (the flaps' retraction altitude).
  virtual std::vector<double> FlightConstants(const trajectory::FlightSeries&, const ModelOptions&) const {
    return {};
  }
  virtual void PrepareStep(const StepInput&, KinematicStepData*) const {}
  virtual void ModifyStep(EffectParameters<double> p, StepModifiers<double>* m) const = 0;
  virtual void ModifyStep(EffectParameters<EffectJet> p, StepModifiers<EffectJet>* m) const = 0;
  virtual bool shifts_cd0() const { return false; }
  // cd0 at pressure altitude h [m], true airspeed v [m/s] and temperature tau [K].
  virtual void ShiftCd0(EffectParameters<double> p, const double* constants, const double& h, const double& v,
                        const double& tau, double* cd0) const = 0;
  virtual void ShiftCd0(EffectParameters<EffectJet> p, const double* constants, const EffectJet& h,
                        const EffectJet& v, const EffectJet& tau, EffectJet* cd0) const = 0;
  // The observed speed is not the airspeed: the effect's own observation term
  // of it at a step (blocks: the state {h, V}, then the effect's per-flight
  // block), replacing the base model's speed observation.
  virtual bool observes_speed() const { return false; }
  virtual ceres::CostFunction* SpeedObservation(double /*speed_obs_mps*/, double /*sigma_mps*/) const {
    return nullptr;
  }
};

// The step hooks written once as templates on the scalar: a derived class
// defines `template <typename T> void Modify(EffectParameters<T>,
// StepModifiers<T>*) const` and/or `template <typename T> void Cd0(...)
// const` (same arguments as ShiftCd0), and the helper instantiates them for
// the scalars the model evaluates with.
template <class Derived>
class EffectWithStep : public Effect {
 public:
  void ModifyStep(EffectParameters<double> p, StepModifiers<double>* m) const final { self().Modify(p, m); }
  void ModifyStep(EffectParameters<EffectJet> p, StepModifiers<EffectJet>* m) const final { self().Modify(p, m); }
  void ShiftCd0(EffectParameters<double> p, const double* k, const double& h, const double& v, const double& tau,
                double* cd0) const final {
    self().Cd0(p, k, h, v, tau, cd0);
  }
  void ShiftCd0(EffectParameters<EffectJet> p, const double* k, const EffectJet& h, const EffectJet& v,
                const EffectJet& tau, EffectJet* cd0) const final {
    self().Cd0(p, k, h, v, tau, cd0);
  }

  // The defaults change nothing; a derived class hides the one it defines.
  template <typename T>
  void Modify(EffectParameters<T>, StepModifiers<T>*) const {}
  template <typename T>
  void Cd0(EffectParameters<T>, const double*, const T&, const T&, const T&, T*) const {}

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace ste::model
