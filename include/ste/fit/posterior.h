// Posterior sampling of a fitted STE model, started from its MAP point:
// NUTS (default) or random-walk Metropolis over the unconstrained parameters,
// then summaries of C_D0, e, k and the masses on their natural scale, with
// convergence diagnostics and warnings.
//
//   mcmc::SamplerOptions so;            // 4 chains, 500 warm-up, 2000 draws
//   fit::Posterior p = fit::SamplePosterior(model, map, so, {}, nullptr);
//   std::cout << p.cd0.mean << " +- " << p.cd0.sd << "\n";
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "ste/diagnostics/diagnostics.h"
#include "ste/fit/e_path.h"
#include "ste/fit/map_fit.h"
#include "ste/mcmc/run.h"
#include "ste/mcmc/stan_csv.h"
#include "ste/model/log_density.h"
#include "ste/model/ste_model.h"

namespace ste::fit {

struct ChainDiagnostics {
  int divergences = 0, divergences_warmup = 0, max_depth_hits = 0;
  double ebfmi = NAN, step_size = NAN, mean_leapfrogs = NAN, mean_accept = NAN;
  double warmup_seconds = 0, sampling_seconds = 0;
  int64_t evaluations = 0;
  bool interrupted = false;
  std::string error;
};

// Where the sampler's Laplace whitening, and the chains' start, was centred:
// the MAP point; the conditional mode at e's prior midpoint (WhiteningCentre:
// the MAP of e near a bound); or the conditional mode at the mode of e's
// Laplace marginal (MarginalModeAlongE, the default wherever the profile along
// e is complete).
enum class WhiteningCentreKind { kMap, kMidpointOfE, kMarginalModeOfE };
const char* ToString(WhiteningCentreKind kind);  // "map", "midpoint_of_e", "marginal_mode_of_e"

struct Posterior {
  mcmc::SampleResult raw;  // sampler statistics; its draws are `values` (only those are kept)
  // Quantities written per draw (constrained scale): cd0, e, k, then one mean
  // mass per flight ("mass_flight.<f>"), then per-step masses ("mass_step.<f>.<t>") when the
  // model has them, then "thrust_factor" when the thrust level is sampled, then
  // "idle_thrust_level" when idle descents sample theirs.
  std::vector<std::string> names;
  std::vector<Eigen::MatrixXd> values;  // per chain: draws x names.size()
  diagnostics::ParameterSummary cd0, e, k;
  // The sampled thrust level ("thrust_factor", the last recorded quantity), and
  // its posterior correlations with C_D0 and with each flight's mass; absent
  // (has_thrust_factor false) when the level is held fixed.
  bool has_thrust_factor = false;
  diagnostics::ParameterSummary thrust_factor;
  double thrust_factor_cd0_corr = NAN;
  std::vector<double> thrust_factor_mass_corr;
  // The sampled idle thrust level of idle descents, and its correlation with C_D0.
  bool has_idle_thrust_level = false;
  diagnostics::ParameterSummary idle_thrust_level;
  double idle_thrust_level_cd0_corr = NAN;
  std::vector<diagnostics::ParameterSummary> flight_mass;   // per flight
  std::vector<diagnostics::ParameterSummary> step_mass;     // every per-step mass, if any
  std::vector<ChainDiagnostics> chains;
  int draws_per_chain = 0;  // draws in every chain: all chains have this many (fewer if interrupted)
  std::vector<int> draws_completed;  // per chain, before an interrupted run cut them to draws_per_chain
  bool interrupted = false;
  bool reparameterised = false;
  // Whether C_D0 and the masses were sampled as offsets from their conditional
  // modes along e (SetShearAlongE); false when a mode on that path lies on a bound.
  bool sheared_along_e = false;
  model::Cd0Transform cd0_transform = model::Cd0Transform::kLog;  // see Cd0TransformFor
  WhiteningCentreKind whitening_centre = WhiteningCentreKind::kMap;
  double whitening_centre_e = NAN;  // e at that centre
  // Among them kEPiledAtBound (more than 10 % of the draws of e within 1 % of
  // a prior bound) and kCd0PiledAtZero (C_D0's 5 % quantile below 0.001).
  std::vector<Finding> warnings;
  bool e_piled_at_bound() const { return Contains(warnings, FindingCode::kEPiledAtBound); }
  bool cd0_piled_at_zero() const { return Contains(warnings, FindingCode::kCd0PiledAtZero); }
  double seconds = 0;
};

// Samples the posterior. `stop` may be null; when it turns true the chains stop
// and what was drawn is summarised (interrupted = true). With `reparameterise`
// (default) the sampler runs on z = L^T P (u - u_MAP), the Laplace-whitened
// coordinates (model/laplace_preconditioner.h): an exact linear change of
// variables, so the posterior is the same; the draws mix far better.
// @throw std::invalid_argument if the options are invalid.
Posterior SamplePosterior(const model::SteModel& model, const MapResult& map, const mcmc::SamplerOptions& options,
                          const mcmc::ProgressCallback& progress, const std::atomic<bool>* stop,
                          bool reparameterise = true);

// C_D0's transform for the sampler: the softplus when the MAP puts C_D0 within
// 3 Laplace sd of 0 (or below 1 % of its prior mean, or without a Laplace sd),
// exp otherwise (model/log_density.h says why each). Both are exact changes of
// variables: the choice moves no posterior quantity, only the sampler's geometry.
model::Cd0Transform Cd0TransformFor(const model::SteModel& model, const MapResult& map);

// One chain as Stan CSV with the constrained quantities of Posterior::names.
// `flight_names` (FlightNames in pipeline.h), if given, are written as
// configuration comments "# flight.<n> = <name>", n as in mass_flight.<n>.
mcmc::StanCsvChain PosteriorStanCsv(const Posterior& p, int chain, const std::string& model_name,
                                    const std::vector<std::string>& flight_names = {});

}  // namespace ste::fit
