// Prints the library's default of every tool option that has one, as
// "<tool> <option> <value>" lines, the value formatted as the command-line
// parser shows a default (operator<< with the stream's default precision).
// defaults_test.sh compares them with each tool's --help.
#include <iostream>
#include <sstream>
#include <string>

#include "ste/fit/pipeline.h"
#include "ste/gap/diagnose.h"
#include "ste/gap/holdout.h"
#include "ste/gap/validate.h"
#include "ste/sim/simulator.h"

namespace {

template <typename T>
void Line(const char* tool, const char* option, const T& value) {
  std::ostringstream s;
  s << value;
  std::cout << tool << " " << option << " " << s.str() << "\n";
}

}  // namespace

int main() {
  using namespace ste;
  const fit::FitRequest req;
  const model::ModelOptions& mo = req.model;
  const mcmc::SamplerOptions& so = req.sampler;
  const trajectory::PreprocessOptions& po = req.preprocess;
  for (const char* tool : {"ste_fit", "ste_logdensity"}) {
    Line(tool, "--model", model::ToString(mo.kind));
    Line(tool, "--engine", aircraft::ToString(req.engine_choice));
    Line(tool, "--thrust-form", physics::ToString(mo.thrust_form));
    Line(tool, "--sigma-cd", mo.sigma_cd);
    Line(tool, "--climb-floor", po.climb_floor_ft);
    Line(tool, "--climb-ceiling", po.climb_ceiling_ft);
    Line(tool, "--max-clean-cl", po.max_clean_lift_coefficient);
  }
  Line("ste_fit", "--global-start", fit::ToString(req.map.global_start));
  Line("ste_fit", "--cd0-prior", mo.cd0_prior_mean);
  Line("ste_fit", "--cd0-prior-sd", mo.cd0_prior_sd);
  Line("ste_fit", "--e-min", mo.e_min);
  Line("ste_fit", "--e-max", mo.e_max);
  Line("ste_fit", "--dT", mo.dT_K);
  Line("ste_fit", "--grid-step", po.grid_step_s);
  Line("ste_fit", "--smoothing-window", po.smoothing_window_s);
  Line("ste_fit", "--max-iterations", req.map.max_iterations);
  Line("ste_fit", "--threads", req.map.threads);
  Line("ste_fit", "--sampler", mcmc::ToString(so.algorithm));
  Line("ste_fit", "--chains", so.chains);
  Line("ste_fit", "--warmup", so.warmup);
  Line("ste_fit", "--draws", so.draws);
  Line("ste_fit", "--seed", so.seed);
  Line("ste_fit", "--target-accept", so.target_accept);
  Line("ste_fit", "--max-depth", so.max_depth);
  Line("ste_fit", "--metric", mcmc::ToString(so.metric));
  Line("ste_fit", "--integrator", mcmc::ToString(so.integrator));
  Line("ste_fit", "--gradient-threads", so.gradient_threads);
  Line("ste_fit", "--sampler-threads", so.threads);

  const sim::FleetOptions fo;
  const sim::SimOptions& base = fo.base;
  Line("ste_sim", "--flights", fo.n_flights);
  Line("ste_sim", "--seed", fo.seed);
  Line("ste_sim", "--e", sim::OswaldInsideFitPrior());
  Line("ste_sim", "--engine", aircraft::ToString(fo.engine));
  Line("ste_sim", "--dT", base.dT_K);
  Line("ste_sim", "--thrust-factor", base.thrust_factor);
  Line("ste_sim", "--cd-noise", base.cd_noise_sd);
  Line("ste_sim", "--cd-noise-interval", base.cd_noise_interval_s);
  Line("ste_sim", "--start-alt", base.start_alt_ft);
  Line("ste_sim", "--end-alt", base.end_alt_ft);
  Line("ste_sim", "--obs-interval", base.obs_interval_s);
  Line("ste_sim", "--jitter", base.obs.interval_jitter_s);
  Line("ste_sim", "--gap-probability", base.obs.gap_probability);
  Line("ste_sim", "--dt", base.integration_dt_s);
  Line("ste_sim", "--spacing", fo.flight_spacing_s);

  const gap::GapOptions go;
  const gap::ValidateOptions vo;
  Line("ste_gap", "--folds", go.folds);
  Line("ste_gap", "--family-alpha", go.family_alpha);
  Line("ste_gap", "--held-out-alpha", go.held_out_alpha);
  Line("ste_gap", "--seed", go.seed);
  Line("ste_gap", "--climb-floor", po.climb_floor_ft);
  Line("ste_gap", "--climb-ceiling", po.climb_ceiling_ft);
  Line("ste_gap", "--holdout-folds", gap::HoldoutOptions().folds);
  Line("ste_gap", "--validate-sets", vo.sets_per_effect);
  Line("ste_gap", "--validate-flights", vo.flights_per_set);
  return 0;
}
