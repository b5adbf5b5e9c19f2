#include "ste/model/log_density.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ste::model {

double Cd0SoftplusScale(double cd0_prior_mean) {
  return cd0_prior_mean > 0.0 ? 0.05 * cd0_prior_mean : 0.001;
}

SteLogDensity::SteLogDensity(const SteModel& model, Cd0Transform cd0_transform)
    : model_(model), fused_(KinematicFusedGradient::Create(model)) {
  const int n = model.program.num_parameters();
  transforms_.resize(n);
  for (const ParameterBlock& b : model.program.blocks())
    for (int i = 0; i < b.size; ++i) {
      const double lo = b.lower[i], hi = b.upper[i];
      mcmc::Bijection t = mcmc::Bijection::Identity();
      // e's prior is uniform on its bounds: the probit makes it N(0, 1) (transforms.h).
      const bool polar = model.polar_block >= 0 && &b == &model.program.block(model.polar_block);
      const bool uniform = polar && i == 1;
      if (std::isfinite(lo) && std::isfinite(hi))
        t = uniform ? mcmc::Bijection::ProbitInterval(lo, hi) : mcmc::Bijection::Interval(lo, hi);
      else if (std::isfinite(lo) && polar && i == 0 && cd0_transform == Cd0Transform::kSoftplus)
        t = mcmc::Bijection::SoftplusLowerBound(lo, Cd0SoftplusScale(model.options.cd0_prior_mean));
      else if (std::isfinite(lo)) t = mcmc::Bijection::LowerBound(lo);
      transforms_[b.offset + i] = t;
    }
  if (model.polar_block >= 0) i_cd0_ = model.program.block(model.polar_block).offset;
  terms_ = PosteriorTerms(model.program);
  if (terms_.size() == model.program.terms().size()) terms_.clear();  // all: the program's own loop
}

bool SteLogDensity::GenericCost(const double* x, double* cost, double* grad) const {
  if (terms_.empty()) return grad ? model_.program.CostAndGradient(x, cost, grad) : model_.program.Cost(x, cost);
  *cost = 0.0;
  if (grad) std::fill(grad, grad + model_.program.num_parameters(), 0.0);
  return model_.program.AccumulateTerms(x, terms_, cost, grad);
}

void SteLogDensity::SetShearAlongE(const std::vector<int>& params, const std::vector<double>& knots_ue,
                                   const std::vector<std::vector<double>>& shifts) {
  if (i_cd0_ < 0) throw std::invalid_argument("SetShearAlongE: the model has no polar block");
  if (shifts.size() != params.size()) throw std::invalid_argument("SetShearAlongE: one shift path per parameter");
  for (int p : params)
    if (p < 0 || p >= Dimension() || p == e_index())
      throw std::invalid_argument("SetShearAlongE: parameter index " + std::to_string(p) + " out of range");
  ShearPaths paths(knots_ue, shifts);
  shear_params_ = params;
  shear_paths_ = std::move(paths);
}

Eigen::VectorXd SteLogDensity::ToPlain(const Eigen::VectorXd& u) const {
  Eigen::VectorXd w = u;
  if (!sheared()) return w;
  std::vector<double> s;
  shear_paths_.Evaluate(u[e_index()], &s, nullptr);
  for (size_t j = 0; j < shear_params_.size(); ++j) w[shear_params_[j]] += s[j];
  return w;
}

Eigen::VectorXd SteLogDensity::FromPlain(const Eigen::VectorXd& w) const {
  Eigen::VectorXd u = w;
  if (!sheared()) return u;
  std::vector<double> s;
  shear_paths_.Evaluate(w[e_index()], &s, nullptr);
  for (size_t j = 0; j < shear_params_.size(); ++j) u[shear_params_[j]] -= s[j];
  return u;
}

std::vector<std::pair<int, double>> SteLogDensity::ShearSlopes(const Eigen::VectorXd& u) const {
  std::vector<std::pair<int, double>> out;
  if (!sheared()) return out;
  std::vector<double> s, slope;
  shear_paths_.Evaluate(u[e_index()], &s, &slope);
  for (size_t j = 0; j < shear_params_.size(); ++j) out.emplace_back(shear_params_[j], slope[j]);
  return out;
}

std::vector<std::string> SteLogDensity::ParameterNames() const {
  std::vector<std::string> names(transforms_.size());
  for (const ParameterBlock& b : model_.program.blocks()) {
    if (b.name == "polar") {
      names[b.offset] = "cd0";
      names[b.offset + 1] = "e";
      continue;
    }
    for (int i = 0; i < b.size; ++i) names[b.offset + i] = b.size == 1 ? b.name : b.name + "." + std::to_string(i + 1);
  }
  return names;
}

Eigen::VectorXd SteLogDensity::ToUnconstrained(const std::vector<double>& x, double inside) const {
  Eigen::VectorXd u(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const auto& t = transforms_[i];
    double xi = x[i];
    if (t.bounded()) {
      const double w = (t.hi - t.lo) * inside;
      xi = std::min(std::max(xi, t.lo + w), t.hi - w);
    } else if (t.lower_bounded_only()) {
      xi = std::max(xi, t.lo + std::max(1e-9 * std::fabs(t.lo), 1e-9));
    }
    u[i] = t.Inverse(xi);
  }
  return FromPlain(u);
}

void SteLogDensity::ToConstrained(const Eigen::VectorXd& u_in, std::vector<double>* x) const {
  const Eigen::VectorXd u = ToPlain(u_in);
  x->resize(u.size());
  for (int i = 0; i < u.size(); ++i) (*x)[i] = transforms_[i].Value(u[i]);
}

double SteLogDensity::Evaluate(const Eigen::VectorXd& u_in, Eigen::VectorXd* grad) const {
  const int n = Dimension();
  // The shear moves a few coordinates: evaluate at the plain point, then carry
  // the gradient back by the chain rule (unit Jacobian determinant).
  thread_local Eigen::VectorXd u_plain;
  thread_local std::vector<double> shear_value, shear_slope;
  const Eigen::VectorXd* up = &u_in;
  if (sheared()) {
    u_plain = u_in;
    shear_paths_.Evaluate(u_in[e_index()], &shear_value, grad ? &shear_slope : nullptr);
    for (size_t j = 0; j < shear_params_.size(); ++j) u_plain[shear_params_[j]] += shear_value[j];
    up = &u_plain;
  }
  const Eigen::VectorXd& u = *up;
  // Per-thread work space: chains evaluate concurrently, and the gradient path
  // should not allocate per call.
  thread_local std::vector<double> x, gx;
  x.resize(n);
  double log_jac = 0.0;
  for (int i = 0; i < n; ++i) {
    x[i] = transforms_[i].Value(u[i]);
    log_jac += transforms_[i].LogJacobian(u[i]);
  }
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  double cost = 0.0;
  if (grad == nullptr) {
    const bool ok = fused_ ? fused_->CostAndGradient(x.data(), &cost, nullptr) : GenericCost(x.data(), &cost, nullptr);
    if (!ok || !std::isfinite(cost)) return kNegInf;
    return -cost + log_jac;
  }
  gx.resize(n);
  const bool ok = fused_ ? fused_->CostAndGradient(x.data(), &cost, gx.data())
                         : GenericCost(x.data(), &cost, gx.data());
  if (!ok || !std::isfinite(cost)) return kNegInf;
  grad->resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& t = transforms_[i];
    (*grad)[i] = -gx[i] * t.DxDu(u[i]) + t.DLogJacobianDu(u[i]);
  }
  if (sheared())
    for (size_t j = 0; j < shear_params_.size(); ++j) (*grad)[e_index()] += (*grad)[shear_params_[j]] * shear_slope[j];
  const double lp = -cost + log_jac;
  return std::isfinite(lp) ? lp : kNegInf;
}

}  // namespace ste::model
