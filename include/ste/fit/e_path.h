// The posterior along e, its weakly identified direction: the conditional
// modes of every other parameter with e held, e's Laplace marginal along them,
// and what the sampler builds on them (where the Laplace whitening is centred,
// and the shear along e, SteLogDensity::SetShearAlongE).
//
//   std::vector<double> x0 = fit::WhiteningCentre(model, map.x);
//   model::SteLogDensity target(model);
//   fit::EProfile profile = fit::ProfileAlongE(model, x0, target);
//   fit::SetShearAlongE(model, profile, &target);
//   std::vector<double> centre;
//   if (fit::MarginalModeAlongE(model, profile, &centre)) { ... whiten at centre ... }
#pragma once

#include <vector>

#include "ste/model/log_density.h"
#include "ste/model/ste_model.h"

namespace ste::fit {

// C_D0 below 1 % of its prior mean: on its bound for the whitening, the shear
// and the choice of its transform.
bool Cd0OnItsBound(const model::SteModel& m, double cd0);

// The conditional mode of every parameter but e with e fixed at e_value, by a
// local solve from x with e held constant (a subset manifold: pinning e by
// near-equal bounds stops the trust region at its first step).
// Returns false if the solve gives no finite point.
bool ConditionalModeAtE(const model::SteModel& m, const std::vector<double>& x, double e_value,
                        std::vector<double>* out);

// Where the profile along e starts (and the whitening's centre when the
// profile is incomplete): the MAP point, or, when the MAP of e lies within 5 % of a bound of its
// prior (kinematic model), the conditional mode with e at the prior's midpoint,
// unless that mode puts C_D0 (below 1 % of its prior mean), a mass or an effect
// parameter on a bound.
std::vector<double> WhiteningCentre(const model::SteModel& m, const std::vector<double>& x_map);

// The conditional modes at e's probit coordinate u_e = -3, -2, ..., 3 (its
// uniform prior's N(0, 1) range), solved outwards from `centre`, each from its
// neighbour's mode, and e's Laplace log marginal at each:
//   log p(u_e) ~ log q(x_k) - 1/2 log det H_k + 1/2 g_k^T H_k^-1 g_k,
// q the sampler's density (with every transform's Jacobian, so the probit's
// N(0, 1) is in it), H_k the Gauss-Newton Hessian of -log q and g_k the
// gradient of log q, both in every unconstrained coordinate but u_e, at x_k.
// x_k is a mode of the MAP objective, which holds the marginal's volume term
// the sampled density leaves out; g_k is q's rise from there to its own mode.
struct EProfile {
  std::vector<double> knots;               // u_e
  std::vector<std::vector<double>> modes;  // the conditional mode x_k (constrained) per knot
  std::vector<double> log_marginal;        // per knot, up to a constant; NaN if H_k could not be factorised
  // Every knot solved and no global parameter (C_D0, a mass, an effect) on a
  // bound at any of them. False for the paper's model (no profile is taken).
  bool complete = false;
};
EProfile ProfileAlongE(const model::SteModel& m, const std::vector<double>& centre,
                       const model::SteLogDensity& target);

// Sets target's shear along e from a complete profile: C_D0, the flight masses
// and the effect parameters (not the latent states) follow their conditional
// modes' path. Leaves the target unsheared for an incomplete profile.
void SetShearAlongE(const model::SteModel& m, const EProfile& profile, model::SteLogDensity* target);
// ProfileAlongE from `centre`, then the above.
void SetShearAlongE(const model::SteModel& m, const std::vector<double>& centre, model::SteLogDensity* target);

// The conditional mode at the mode of e's Laplace marginal: the vertex of the
// parabola through the best knot and its two neighbours (the best knot itself
// at the ends of the profile). False, with *x untouched, for an incomplete
// profile or a failed solve.
bool MarginalModeAlongE(const model::SteModel& m, const EProfile& profile, const model::SteLogDensity& target,
                        std::vector<double>* x);

}  // namespace ste::fit
