// The log normaliser of the kinematic model's trajectory prior, as a function
// of the flight's mass.
//
// The kinematic model's prior on a flight's latent trajectory x = (h_t, V_t)
// is the smoothness random walk times the Delta C_D factor,
//   p(x | m, theta) = S(x) prod_t N(Delta C_D_t(x, m, theta) | 0, sigma_cd) / Z(m),
// and Delta C_D_t depends on the states through m (a_t + g VS_t / V_t) / (q_t S):
// the heavier the aircraft, the tighter the factor holds the trajectory, and
// the smaller the volume Z(m) it leaves. Dropping 1/Z(m) (as the paper's
// formulation does) is the errors-in-variables trap: the unnormalised density
// prefers light aircraft and, along the C_D0-k-mass ridge, high C_D0 and low e
// (on simulated climbs the posterior masses then sit low and C_D0 high by more
// than their sd).
//
// In the Laplace (Gauss-Newton) approximation at a reference trajectory x_ref,
//   -log Z(m) = 1/2 log det H(m) + const,  H(m) = J_s^T J_s + J_d(m)^T J_d(m) + eps I,
// with J_s, J_d the Jacobians of the whitened smoothness and Delta C_D residuals
// with respect to the flight's states, and eps I a proper, mass-independent
// reference for the levels of h and V that neither term pins. x_ref is the
// preprocessed trajectory; the dependence on the states themselves, on C_D0
// and on e is second order (the direct terms of d Delta C_D / dV are small
// against the differencing ones) and is left out.
//
// phi(m) = 1/2 log det H(m) is tabulated on 9 masses uniform in log m over the
// mass bounds and interpolated (cubic Hermite, C1); the model adds -phi(m) to
// its cost through MassLogDetCost, a least-squares residual
// r = sqrt(2 (c - phi(m))) so that Ceres and the sampler see the same density.
//
// The MAP point. The joint mode over (theta, states) is not the mode of the
// marginal posterior of theta: integrating the states out adds
// -1/2 log det(H(m) + H_obs), H_obs from the observation terms. With it the
// MAP objective is the Laplace approximation of the marginal posterior; the
// term is ResidualTerm::kMapOnly, which the sampler leaves out. (Without
// either term the two log-dets nearly cancel in the drag-dominated directions,
// which is why a joint MAP without either term can sit closer to the truth
// than its posterior.)
//
//   auto [prior, post] = TabulateStateLogDets(model, flight, lower, upper);
//   program.AddTerm(MassLogDetCost::Create(prior, -1), {mass_block}, ResidualTerm::kPrior);
//   program.AddTerm(MassLogDetCost::Create(post, +1), {mass_block}, ResidualTerm::kMapOnly);
#pragma once

#include <ceres/sized_cost_function.h>

#include <array>
#include <vector>

#include "ste/model/ste_model.h"

namespace ste::model {

struct LogNormaliserTable {
  double log_m0 = 0.0, dlog = 0.0;  // grid: log m_i = log_m0 + i dlog
  std::vector<double> phi;          // 1/2 log det H at the grid points

  // phi(m) and dphi/dm; linear in log m outside the grid.
  double Value(double mass_kg, double* dphi_dm = nullptr) const;
};

// Which terms form H: the trajectory prior (smoothness and Delta C_D), or the
// prior and the observations (the posterior precision of the states).
enum class StateHessian { kPriorOnly, kWithObservations };

// 1/2 log det H at each mass, for both choices of H ([0] prior only, [1] with
// the observations), the flight's terms evaluated at the program's initial
// values with its mass set. The mass-independent terms are assembled once.
// @throw std::invalid_argument if the flight has no per-flight mass,
// std::runtime_error if H is not positive definite.
std::array<std::vector<double>, 2> StateLogDets(const SteModel& model, int flight, const std::vector<double>& masses);
double StateLogDet(const SteModel& model, int flight, double mass_kg, StateHessian which);

// Both tables on `points` masses uniform in log m from lower_kg to upper_kg.
// @throw std::invalid_argument on bad bounds.
std::array<LogNormaliserTable, 2> TabulateStateLogDets(const SteModel& model, int flight, double lower_kg,
                                                       double upper_kg, int points = 9);

// Cost 0.5 r^2 = sign * phi(m) + offset, offset such that it is positive on the
// table's masses: sign -1 adds -phi (the normaliser), +1 adds +phi (the volume).
class MassLogDetCost : public ceres::SizedCostFunction<1, 1> {
 public:
  MassLogDetCost(LogNormaliserTable table, int sign);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  static ceres::CostFunction* Create(LogNormaliserTable table, int sign) {
    return new MassLogDetCost(std::move(table), sign);
  }
  const LogNormaliserTable& table() const { return table_; }

 private:
  LogNormaliserTable table_;
  double sign_, offset_;
};

}  // namespace ste::model
