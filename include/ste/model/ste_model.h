// The STE model of one aircraft type over one or more flights, as a
// ModelProgram plus the layout needed to read results back.
//
//   auto spec = aircraft::AircraftDatabase::Builtin().Find("B744");
//   model::ModelOptions opts;                       // kinematic model by default
//   model::SteModel m = model::BuildSteModel(spec, flights, opts);
//   fit::MapResult r = fit::FitMap(m, {});          // MAP point, Laplace sd
#pragma once

#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/model_options.h"
#include "ste/model/effect_residuals.h"
#include "ste/model/program.h"
#include "ste/model/residuals.h"
#include "ste/trajectory/flight.h"

namespace ste::model {

struct SteModel;

// Flight f's recorded mass (FlightSeries::mass_obs_kg) carried back to its first
// step with the model's fuel burn: the mean of m_rec(t) + burned(t) over the
// steps that have one; NaN without a recorded mass.
double RecordedStartMass(const SteModel& m, int f);

// The along-track wind's rate dW/dt at step t (FlightSeries::wind_accel_mps2),
// 0 where the series has none: the kinematic model adds it to dV/dt in the
// energy balance.
double WindAcceleration(const trajectory::FlightSeries& f, size_t t);
// The load factor n = 1 / cos(roll) of step t from a recorded roll angle
// (FlightSeries::load_factor), 1 where none was recorded.
double RollLoadFactor(const trajectory::FlightSeries& f, size_t t);

// The thrust a series' energy balance takes: idle in a descent, maximum climb
// in a climb (climb, climb-high). @throw std::invalid_argument for a phase the
// model has no thrust for (ground, initial climb, cruise, level, approach).
ThrustRegime RegimeOf(const trajectory::FlightSeries& f);

struct FlightLayout {
  int mass_block = -1;               // per-flight mass (kPerFlight, kTied); -1 otherwise
  std::vector<int> step_mass_blocks;  // per-step masses (kPerStep, kTied)
  std::vector<int> state_blocks;      // per-step latent states
  std::vector<int> drag_terms;        // index of the Delta C_D term of each step (-1: none)
  std::vector<double> burned_kg;      // fuel burned since the first step (recorded or modelled)
  bool burn_recorded = false;         // burned_kg is the recorded fuel used
  double model_burn_kg = 0;           // the engine model's burn over the series, for comparison
  std::vector<double> tau_K;          // temperature used (observed, or ISA + dT)
  // Per-flight blocks of the active effects (ModelOptions::effects.active, in
  // that order), in the order of each effect's Effect::blocks(); empty where
  // an effect adds none or does not apply to the flight.
  std::vector<std::vector<int>> effect_blocks;
  std::vector<double> burned_icao_kg;  // ICAO-flow fuel burned (the fuel effect scales it)
  std::vector<double> step_burned_kg;  // the burn each step's mass loses, as the effects prepare it (effect models)
  int term_begin = 0, term_end = 0;   // the flight's terms: [term_begin, term_end) of the program
  // A later series of a whole flight: its mass is series tie_to's less
  // tie_burn_kg (sd tie_burn_sd_kg) instead of the type's prior; -1: none.
  int tie_to = -1;
  double tie_burn_kg = 0, tie_burn_sd_kg = 0;
  bool tie_burn_recorded = false;  // B from the recorded fuel used (ModelOptions::recorded_burn)
};

// Everything one step of the fit says, for the per-step output.
struct StepRecord {
  double time_s = 0;
  double h_obs_m = 0, h_m = 0, tas_obs_mps = 0, tas_mps = 0, accel_obs_mps2 = 0, accel_mps2 = 0;
  double vs_obs_mps = 0, vs_mps = 0, gamma_obs_rad = 0, gamma_rad = 0, tau_K = 0;
  double mass_kg = 0, thrust_N = 0, cl = 0, cd_energy = 0, cd_polar = 0, delta_cd = 0;
  bool has_drag_term = false;
};

struct SteModel {
  aircraft::AircraftSpec aircraft;
  ModelOptions options;
  AeroContext context;
  std::vector<trajectory::FlightSeries> flights;
  ModelProgram program;
  int polar_block = -1;  // {cd0, e}
  int thrust_level_block = -1;  // {f} when the thrust level is sampled (ThrustLevel::sampled)
  // Idle descents: their own context (ThrustRegime::kIdle) and sampled level.
  AeroContext idle_context;
  int idle_level_block = -1;  // {f_idle} when a series is an idle descent and IdleThrustLevel::sampled
  // Shared blocks of the active effects (ModelOptions::effects.active, in that order).
  std::vector<std::vector<int>> shared_effect_blocks;
  std::vector<FlightLayout> layout;

  double Cd0(const double* x) const { return x[program.block(polar_block).offset]; }
  double Oswald(const double* x) const { return x[program.block(polar_block).offset + 1]; }
  double K(const double* x) const { return physics::InducedDragFactor(Oswald(x), aircraft.aspect_ratio); }
  // The thrust level f (T = f T_max): the sampled one, or the level held fixed.
  double ThrustLevel(const double* x) const {
    return thrust_level_block >= 0 ? x[program.block(thrust_level_block).offset] : context.thrust_scale;
  }
  // Series f's context (its thrust regime) and the block of its sampled
  // thrust level (-1: held fixed in the context).
  const AeroContext& ContextOf(int f) const {
    return RegimeOf(flights[f]) == ThrustRegime::kIdle ? idle_context : context;
  }
  int LevelBlockOf(int f) const {
    return RegimeOf(flights[f]) == ThrustRegime::kIdle ? idle_level_block : thrust_level_block;
  }
  // The idle thrust level f_idle: sampled, or held fixed (has_idle_descent() says whether any series uses it).
  double IdleThrustLevel(const double* x) const {
    return idle_level_block >= 0 ? x[program.block(idle_level_block).offset] : idle_context.thrust_scale;
  }
  bool has_idle_descent() const;
  // Mass of flight f at step t, and averaged over the flight's window.
  double StepMass(const double* x, int f, int t) const;
  double MeanMass(const double* x, int f) const;
  // Every step of flight f at the parameters x: for the kinematic model the
  // step as the fit evaluates it (effects included), so delta_cd / sigma_cd is
  // the fitted residual at each step with a Delta C_D term.
  std::vector<StepRecord> Steps(const double* x, int f) const;
  // The shared blocks of the effect terms and of a sampled thrust level, each
  // one element named as its parameter (thrust_factor, flap_dcd0, fuel_factor,
  // critical_mach, thrust_level): what a diagnosis reports and holds fixed.
  std::vector<int> SharedEffectBlocks() const;
  // The Delta C_D term of kinematic step t of flight f with effects, as the
  // fit evaluates it, and its blocks (for the sampler's fused gradient).
  KinematicEffectDragResidual EffectDragStep(int f, size_t t, std::vector<int>* blocks) const;
  // The first block of effect e: its shared one, or flight f's (f >= 0); -1 if none.
  int EffectBlockOf(EffectId e, int f = -1) const;
  int num_steps() const;
  int num_drag_terms() const;

 private:
  void FillPaperSteps(const double* x, int f, std::vector<StepRecord>* out) const;
  void FillKinematicSteps(const double* x, int f, std::vector<StepRecord>* out) const;
  // The step modifiers of flight f's active effects at the parameters x (its fuel factor).
  StepModifiers<double> FlightModifiers(const double* x, int f) const;
};

// Builds the model. @throw std::invalid_argument on invalid options or an
// empty flight list (options are validated with ModelOptions::Validate).
SteModel BuildSteModel(const aircraft::AircraftSpec& aircraft, std::vector<trajectory::FlightSeries> flights,
                       const ModelOptions& options);

// Rebuilds with other options, keeping the parameter values x where the layout
// is the same (used to profile sigma_cd).
SteModel RebuildWithOptions(const SteModel& m, const ModelOptions& options);

}  // namespace ste::model
