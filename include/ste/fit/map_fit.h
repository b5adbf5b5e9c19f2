// MAP point of the STE model with Ceres (sparse Cholesky via SuiteSparse),
// an optional NLopt global start over the few shared parameters, and the
// Laplace approximation (Ceres covariance) for C_D0, e, k and flight masses.
//
//   fit::MapOptions opts;               // defaults: global start when needed
//   fit::MapResult r = fit::FitMap(model, opts);
//   std::cout << r.cd0 << " +- " << r.laplace.cd0_sd << "\n";
#pragma once

#include <string>
#include <vector>

#include "ste/fit/finding.h"
#include "ste/model/ste_model.h"

namespace ste::fit {

enum class GlobalStart { kAuto, kAlways, kNever };
const char* ToString(GlobalStart g);
bool FromString(const std::string& s, GlobalStart* g);

struct MapOptions {
  int max_iterations = 500;
  // Ceres' defaults for gradient and parameter tolerance; a relative cost
  // change of 1e-9 moves C_D0 by far less than its Laplace sd.
  double function_tolerance = 1e-9;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  int threads = 1;
  // After the local solve, an NLopt global search over (C_D0, e, mass level)
  // with the latent states of the local solution, a second local solve from
  // its best point, and the better of the two is kept. kAuto does this for
  // problems up to auto_global_max_steps time steps (on a short, sparsely
  // sampled climb the local solve from the prior mean can end in a worse basin
  // than the global start finds), and beyond that, where it costs most and the
  // data leave fewer basins, only when the local solve did not converge or
  // C_D0 ends on its lower bound.
  GlobalStart global_start = GlobalStart::kAuto;
  int global_evaluations = 400;
  int auto_global_max_steps = 20000;
  // Profile sigma_cd (model option estimate_sigma_cd): at most this many
  // alternations between the MAP and sigma_cd = RMS(Delta C_D).
  int sigma_profile_iterations = 6;
  double sigma_cd_floor = 1e-4;
  bool compute_covariance = true;
  bool verbose = false;
  bool Validate(std::string* why) const;
};

struct LaplaceResult {
  bool ok = false;
  std::string message;  // why it failed, if it did
  double cd0_sd = NAN, e_sd = NAN, k_sd = NAN, cd0_e_corr = NAN;
  std::vector<double> flight_mass_sd_kg;  // NaN where not available
  // A sampled thrust level: its sd and its correlations with C_D0 and with
  // each flight's mass (NaN when the level is held fixed).
  double thrust_factor_sd = NAN, thrust_factor_cd0_corr = NAN;
  std::vector<double> thrust_factor_mass_corr;
  double idle_thrust_level_sd = NAN, idle_thrust_level_cd0_corr = NAN;  // a sampled idle level only
};

struct MapResult {
  std::vector<double> x;  // the MAP point, in the model program's layout
  double cost = 0;        // 0.5 sum r^2 at x (negative log density + const)
  double initial_cost = 0;
  bool converged = false;
  std::string termination;      // Ceres termination type
  std::string solver_report;    // Ceres BriefReport
  int iterations = 0;
  bool global_start_used = false;
  bool global_start_improved = false;
  std::string global_start_note;
  double sigma_cd = 0;          // sigma_cd the final solve used
  int sigma_profile_steps = 0;
  double cd0 = NAN, e = NAN, k = NAN;
  double thrust_factor = NAN;  // T = f T_max: the fitted level, or the level held fixed
  bool thrust_factor_sampled = false;
  // The idle thrust level of idle descents (NaN without one), and whether it was sampled.
  double idle_thrust_level = NAN;
  bool idle_thrust_level_sampled = false;
  // e within 0.1 % of its prior's width of a bound (a warning says so). The
  // Laplace sd of e (and of k) is then not a statement about the data, since
  // the mode is the bound, not a stationary point of the density.
  bool e_on_prior_bound = false;
  std::vector<double> flight_mass_kg;  // fitted mass averaged over each flight's window
  double rms_delta_cd = NAN;           // RMS of Delta C_D over the steps with a drag term
  LaplaceResult laplace;
  double map_seconds = 0, global_seconds = 0, covariance_seconds = 0;
  std::vector<Finding> warnings;
};

// @throw std::invalid_argument for invalid options. Numerical failure is
// reported in the result (converged = false, warnings), never thrown.
MapResult FitMap(model::SteModel& model, const MapOptions& options);

// Local Ceres solve from x (in place). Returns the Ceres summary's brief report.
struct LocalSolve {
  double initial_cost = 0, final_cost = 0;
  bool usable = false, converged = false;
  int iterations = 0;
  std::string termination, report;
};
LocalSolve SolveLocal(const model::SteModel& model, std::vector<double>* x, const MapOptions& options);

// NLopt global search over (C_D0, e, mass fraction in [OEW, MTOW]) with the
// latent states at their initial values; writes the best start into x.
// Returns the best cost found, or NaN if nothing could be evaluated.
double GlobalStartSearch(const model::SteModel& model, std::vector<double>* x, const MapOptions& options,
                         std::string* note);

}  // namespace ste::fit
