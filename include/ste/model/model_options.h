// Options of the stochastic total-energy (STE) model: which model, its priors
// and noise levels. Defaults and their reasons are in docs/model.md.
#pragma once

#include <string>

#include "ste/aircraft/aircraft_db.h"
#include "ste/model/effect_id.h"
#include "ste/physics/thrust.h"

namespace ste::model {

// kPaper: Sun et al. (2018) section III-A as printed: independent latent
//   V, a, VS, tau, h, gamma per step with Normal priors centred on the
//   observations, and one mass per step with the type's prior.
// kKinematic: one latent trajectory (h_t, V_t) per flight; vertical speed,
//   acceleration and path angle are its finite-difference derivatives, observed
//   with noise; one mass per flight less the fuel burned. Default.
enum class ModelKind { kPaper, kKinematic };

// How mass enters: kPerStep (the paper: m_t i.i.d. with the type prior),
// kPerFlight (one m_f per flight, m_t = m_f - fuel burned up to t), kTied
// (m_t ~ Normal(m_f - burned, sigma_within), the two others as its limits).
enum class MassModel { kPerStep, kPerFlight, kTied };

const char* ToString(ModelKind k);
bool FromString(const std::string& s, ModelKind* k);
const char* ToString(MassModel m);
bool FromString(const std::string& s, MassModel* m);

// Prior sd of log f of the `thrust` candidate: a level within a factor
// exp(+-2 x 0.15) = 0.74-1.35 of the base at two sd.
inline constexpr double kThrustCandidateLogSd = 0.15;

// The level of the maximum-climb thrust, T = f T_max(V, h, VS, dT), shared by
// the flights of a type. The Bartel-Young maximum-climb model, as OpenAP
// evaluates it, is too low for real climbs (docs/model.md, "Thrust level"),
// so f comes from a calibration record (aircraft/thrust_calibration.h) with a
// prior on its log, log f ~ Normal(log mean, log_sd), and is fitted and sampled
// with the polar. log_sd = 0 holds f at `mean` (f = 1: the uncalibrated model,
// the physics of ste_sim). The kinematic model samples f; the paper's model
// holds it at `mean`.
struct ThrustLevel {
  double mean = 1.0;
  double log_sd = 0.0;
  double lower = 0.5, upper = 2.0;  // bounds of a sampled f
  bool sampled() const { return log_sd > 0; }
};

// Whole flights (docs/model.md, "Whole flights"). An idle descent's thrust is
// f_idle T_idle(V, h), T_idle OpenAP's 7 % of the take-off formula, with
// log f_idle ~ Normal(log mean, log_sd): idle thrust is a few percent of
// take-off thrust and not known better than a factor of about 1.5 (log_sd 0.4:
// 0.45-2.2 at two sd). log_sd 0 holds it at its mean. Shared by the type.
struct IdleThrustLevel {
  double mean = 1.0;
  double log_sd = 0.4;
  double lower = 0.1, upper = 5.0;
  bool sampled() const { return log_sd > 0; }
};

// Series of one whole flight (FlightSeries::flight_key) share one aircraft:
// each later series' mass is the one before it less the fuel burned in
// between, m_next ~ Normal(m_prev - B, sd_B). B is the model's own burn over
// the earlier series plus the gap between them flown as a cruise: at
// kGapTsfc_kg_per_Ns against the drag of a jet at its best-range speed, whose
// lift-to-drag ratio is sqrt(3)/2 of the maximum (V = 3^(1/4) V_md), the
// maximum from the prior polar. sd_B = max(rel_sd B, min_sd_kg): the climb
// to cruise, the cruise speed and the engine are not known better.
inline constexpr double kGapTsfc_kg_per_Ns = 16.5e-6;  // 0.58 lb/(lbf h), a high-bypass turbofan in cruise
inline constexpr double kBestRangeLiftToDragFraction = 0.8660254037844386;  // sqrt(3) / 2
struct SegmentBurn {
  double rel_sd = 0.4;
  double min_sd_kg = 300.0;
};

// Where the series carry a recorded fuel used (a recorder's fuel flow,
// FlightSeries::fuel_used_obs_kg), it replaces the model's burn within each
// series and B of the tie between them, sd_B = max(rel_sd B, min_sd_kg): a
// fuel flowmeter is good to 1-2 % of its reading, and a gap in the record up
// to a minute long is bridged linearly (trajectory::kMaxFuelFlowGap_s).
struct RecordedBurn {
  double rel_sd = 0.02;
  double min_sd_kg = 30.0;
};

struct ModelOptions {
  ModelKind kind = ModelKind::kKinematic;
  MassModel mass_model = MassModel::kPerFlight;  // set by SetKind(); kPaper uses kPerStep

  // Priors on the polar. C_D0 ~ Normal(0.02, 0.1) (paper Table VI). e ~ Normal(e_prior_mean,
  // e_prior_sd) truncated to [e_min, e_max]: a climb does not identify e (C_L barely changes),
  // and on real climbs a flat prior lets e run to whichever bound it is given, with the masses
  // along (docs/model.md, "Prior of e"), so the default carries what is known of transport
  // wings: OpenAP's factors of the bundled types span 0.77-0.86. e_prior_sd = 0 is a flat
  // prior on [e_min, e_max]; UsePaperEPrior() sets the paper's Uniform(0.85, 0.99).
  double cd0_prior_mean = 0.02, cd0_prior_sd = 0.1;
  double e_min = 0.6, e_max = 1.0;
  double e_prior_mean = 0.80, e_prior_sd = 0.05;

  // Noise of Delta C_D = C_D(energy) - C_D(polar). The paper does not state it.
  double sigma_cd = 0.005;
  bool estimate_sigma_cd = false;  // MAP: profiled (never optimised jointly: unbounded density)

  // Paper model: observation sigmas of Table VI (B744 example).
  double sigma_v_mps = 5.0, sigma_a_mps2 = 0.5, sigma_vs_mps = 2.0, sigma_tau_K = 2.0;
  double sigma_h_m = 20.0, sigma_gamma_deg = 2.0;

  // Kinematic model: observation noise of the latent trajectory and its
  // smoothness (random-walk acceleration and vertical acceleration per sqrt(s)).
  double obs_sigma_h_m = 7.5;        // 25 ft quantisation (2.2 m sd) plus barometric noise
  double obs_sigma_v_mps = 1.0;      // 1 kt quantisation plus unmodelled wind variation
  double obs_sigma_vs_mps = 0.6;     // 64 ft/min quantisation plus latency of the vertical rate
  double accel_walk_sd_mps2 = 0.08;  // change of dV/dt per sqrt(second)
  double vaccel_walk_sd_mps2 = 0.25; // change of dh/dt per second, per sqrt(second)

  // Mass: within-flight spread (kTied) and fuel burn (kPerFlight, kTied).
  double mass_within_sd_kg = 0.0;
  // m_t = m_f - burned; flow from the recorded fuel flow where the series has
  // it (RecordedBurn), else the ICAO climb-out flow scaled by thrust.
  bool fuel_burn = true;
  // A recorded mass (a `mass` column: flight-recorder data, or an operator's
  // figure) observes the flight's mass: m_f ~ Normal(m_rec, rel_sd m_rec), with
  // m_rec the recorded masses carried back to the first step by the model's own
  // fuel burn. ADS-B data cannot tell a thrust level from a mass (both scale the
  // energy balance), so a known mass is what anchors the others. Off: the
  // column is only compared with the fit. Models with one mass per flight.
  bool use_recorded_mass = true;
  double recorded_mass_rel_sd = 0.005;
  // Kinematic model, one mass per flight: include -log Z(m), the mass-dependent
  // normaliser of the trajectory prior (state_prior_normaliser.h). Without it the
  // density prefers light aircraft (the errors-in-variables trap).
  bool state_prior_normaliser = true;

  double dT_K = 0.0;  // ISA deviation assumed when the data have no temperature
  // Paper model, for the sampler only: state element 1 is z = Delta C_D / sigma_cd
  // instead of a (PaperDeltaAcceleration). Same posterior, no thin curved shell.
  bool paper_delta_states = false;
  physics::ThrustForm thrust_form = physics::ThrustForm::kSmooth;
  // Candidate unmodelled effects of the sim-to-real diagnosis (ste_gap), each
  // a plug-in of the kinematic model (model/effect.h, model/effect_registry.h).
  EffectTerms effects;  // kinematic model only
  ThrustLevel thrust_level;
  IdleThrustLevel idle_thrust;  // idle descents (FlightPhase::kDescent, kDescentLow)
  SegmentBurn segment_burn;     // series of one whole flight
  RecordedBurn recorded_burn;   // ... where the file records the fuel flow

  // Switches kind and the mass model that goes with it.
  void SetKind(ModelKind k) {
    kind = k;
    mass_model = (k == ModelKind::kPaper) ? MassModel::kPerStep : MassModel::kPerFlight;
  }
  bool Validate(std::string* why) const;
  bool e_prior_flat() const { return !(e_prior_sd > 0); }
  void UsePaperEPrior() { e_min = 0.85, e_max = 0.99, e_prior_sd = 0.0, e_prior_mean = 0.92; }
  // sd of the prior of e: the truncated Normal's, or (e_max - e_min) / sqrt(12) when flat.
  double EPriorSd() const;
  // "Normal(0.8, 0.05) truncated to [0.6, 1]" or "uniform on [0.85, 0.99]", for messages.
  std::string EPriorText() const;
  // The thrust level the model is built with: thrust_level as the active
  // effects adjust it (Effect::AdjustThrustLevel: the `thrust` effect widens
  // its prior to kThrustCandidateLogSd); held at its mean in the paper's model.
  ThrustLevel EffectiveThrustLevel() const;
};

}  // namespace ste::model
