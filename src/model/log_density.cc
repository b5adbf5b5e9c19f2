#include "ste/model/log_density.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ste::model {

SteLogDensity::SteLogDensity(const SteModel& model) : model_(model), fused_(KinematicFusedGradient::Create(model)) {
  const int n = model.program.num_parameters();
  transforms_.resize(n);
  for (const ParameterBlock& b : model.program.blocks())
    for (int i = 0; i < b.size; ++i) {
      const double lo = b.lower[i], hi = b.upper[i];
      mcmc::Bijection t = mcmc::Bijection::Identity();
      if (std::isfinite(lo) && std::isfinite(hi)) t = mcmc::Bijection::Interval(lo, hi);
      else if (std::isfinite(lo)) t = mcmc::Bijection::LowerBound(lo);
      transforms_[b.offset + i] = t;
    }
  terms_ = PosteriorTerms(model.program);
  if (terms_.size() == model.program.terms().size()) terms_.clear();  // all: the program's own loop
}

bool SteLogDensity::GenericCost(const double* x, double* cost, double* grad) const {
  if (terms_.empty()) return grad ? model_.program.CostAndGradient(x, cost, grad) : model_.program.Cost(x, cost);
  *cost = 0.0;
  if (grad) std::fill(grad, grad + model_.program.num_parameters(), 0.0);
  return model_.program.AccumulateTerms(x, terms_, cost, grad);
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
    if (t.kind == mcmc::Bijection::Kind::kInterval) {
      const double w = (t.hi - t.lo) * inside;
      xi = std::min(std::max(xi, t.lo + w), t.hi - w);
    } else if (t.kind == mcmc::Bijection::Kind::kLowerBound) {
      xi = std::max(xi, t.lo + std::max(1e-9 * std::fabs(t.lo), 1e-9));
    }
    u[i] = t.Inverse(xi);
  }
  return u;
}

void SteLogDensity::ToConstrained(const Eigen::VectorXd& u, std::vector<double>* x) const {
  x->resize(u.size());
  for (int i = 0; i < u.size(); ++i) (*x)[i] = transforms_[i].Value(u[i]);
}

double SteLogDensity::Evaluate(const Eigen::VectorXd& u, Eigen::VectorXd* grad) const {
  const int n = Dimension();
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
  const double lp = -cost + log_jac;
  return std::isfinite(lp) ? lp : kNegInf;
}

}  // namespace ste::model
