#include "ste/model/program.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ste::model {

int ModelProgram::AddBlock(const std::string& name, const std::vector<double>& initial) {
  ParameterBlock b;
  b.name = name;
  b.offset = num_parameters();
  b.size = static_cast<int>(initial.size());
  b.lower.assign(b.size, -std::numeric_limits<double>::infinity());
  b.upper.assign(b.size, std::numeric_limits<double>::infinity());
  initial_.insert(initial_.end(), initial.begin(), initial.end());
  blocks_.push_back(std::move(b));
  max_block_size_ = std::max(max_block_size_, blocks_.back().size);
  return static_cast<int>(blocks_.size()) - 1;
}

void ModelProgram::SetBounds(int block, int element, double lower, double upper) {
  if (!(lower < upper)) throw std::invalid_argument("ModelProgram::SetBounds: lower must be below upper");
  blocks_.at(block).lower.at(element) = lower;
  blocks_.at(block).upper.at(element) = upper;
}

void ModelProgram::SetElementConstant(int block, int element) {
  ParameterBlock& b = blocks_.at(block);
  if (element < 0 || element >= b.size) throw std::invalid_argument("ModelProgram::SetElementConstant: no such element");
  if (std::find(b.constant_elements.begin(), b.constant_elements.end(), element) == b.constant_elements.end())
    b.constant_elements.push_back(element);
}

void ModelProgram::AddTerm(ceres::CostFunction* cost, std::vector<int> blocks, ResidualTerm::Kind kind, int flight,
                           int step, ResidualTerm::Observes observes) {
  ResidualTerm t;
  t.cost.reset(cost);
  const auto& sizes = cost->parameter_block_sizes();
  if (sizes.size() != blocks.size()) throw std::invalid_argument("ModelProgram::AddTerm: block count mismatch");
  for (size_t i = 0; i < blocks.size(); ++i)
    if (blocks_.at(blocks[i]).size != sizes[i])
      throw std::invalid_argument("ModelProgram::AddTerm: block size mismatch for " + blocks_[blocks[i]].name);
  t.blocks = std::move(blocks);
  t.kind = kind;
  if (kind == ResidualTerm::kLogTerm) {
    if (cost->num_residuals() != 1) throw std::invalid_argument("ModelProgram::AddTerm: a log term has one residual");
    has_log_terms_ = true;
  }
  t.flight = flight;
  t.step = step;
  t.observes = observes;
  max_residuals_ = std::max(max_residuals_, cost->num_residuals());
  max_blocks_ = std::max(max_blocks_, static_cast<int>(t.blocks.size()));
  terms_.push_back(std::move(t));
}

bool ModelProgram::TermResiduals(int term, const double* x, double* residuals) const {
  const ResidualTerm& t = terms_[term];
  thread_local std::vector<const double*> params;
  params.resize(t.blocks.size());
  for (size_t i = 0; i < t.blocks.size(); ++i) params[i] = x + blocks_[t.blocks[i]].offset;
  if (!t.cost->Evaluate(params.data(), residuals, nullptr)) return false;
  for (int i = 0; i < t.cost->num_residuals(); ++i)
    if (!std::isfinite(residuals[i])) return false;
  return true;
}

bool ModelProgram::Cost(const double* x, double* cost) const {
  std::vector<double> r(max_residuals_);
  double sum = 0.0;
  for (size_t k = 0; k < terms_.size(); ++k) {
    if (!TermResiduals(static_cast<int>(k), x, r.data())) return false;
    if (terms_[k].kind == ResidualTerm::kLogTerm) {
      sum += 2.0 * r[0];  // enters the cost as r, not r^2 / 2
      continue;
    }
    for (int i = 0; i < terms_[k].cost->num_residuals(); ++i) sum += r[i] * r[i];
  }
  *cost = 0.5 * sum;
  return true;
}

bool ModelProgram::CostAndGradient(const double* x, double* cost, double* grad) const {
  const int n = num_parameters();
  std::fill(grad, grad + n, 0.0);
  *cost = 0.0;
  thread_local std::vector<int> all;
  if (all.size() != terms_.size()) {
    all.resize(terms_.size());
    for (size_t k = 0; k < terms_.size(); ++k) all[k] = static_cast<int>(k);
  }
  if (!AccumulateTerms(x, all, cost, grad)) return false;
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(grad[i])) return false;
  return true;
}

bool ModelProgram::AccumulateTerms(const double* x, const std::vector<int>& terms, double* cost,
                                   double* grad) const {
  thread_local std::vector<double> r, jac_storage;
  thread_local std::vector<const double*> params;
  thread_local std::vector<double*> jacobians;
  r.resize(max_residuals_);
  jac_storage.resize(static_cast<size_t>(max_residuals_) * max_block_size_ * max_blocks_);
  params.resize(max_blocks_);
  jacobians.resize(max_blocks_);
  double sum = 0.0;
  for (int k : terms) {
    const ResidualTerm& t = terms_[k];
    const int nr = t.cost->num_residuals();
    const int nb = static_cast<int>(t.blocks.size());
    for (int i = 0; i < nb; ++i) {
      params[i] = x + blocks_[t.blocks[i]].offset;
      jacobians[i] = jac_storage.data() + static_cast<size_t>(i) * max_residuals_ * max_block_size_;
    }
    if (!t.cost->Evaluate(params.data(), r.data(), grad ? jacobians.data() : nullptr)) return false;
    const bool log_term = t.kind == ResidualTerm::kLogTerm;
    for (int j = 0; j < nr; ++j) {
      if (!std::isfinite(r[j])) return false;
      sum += log_term ? 2.0 * r[j] : r[j] * r[j];
    }
    if (grad == nullptr) continue;
    if (log_term) r[0] = 1.0;  // d cost / d x = J^T 1 for a log term
    // grad += J^T r, Jacobians row-major (nr x block size).
    for (int i = 0; i < nb; ++i) {
      const ParameterBlock& b = blocks_[t.blocks[i]];
      const double* J = jacobians[i];
      for (int c = 0; c < b.size; ++c) {
        double g = 0.0;
        for (int j = 0; j < nr; ++j) g += J[j * b.size + c] * r[j];
        grad[b.offset + c] += g;
      }
    }
  }
  *cost += 0.5 * sum;
  return true;
}

std::unique_ptr<ceres::Problem> ModelProgram::MakeProblem(double* x) const {
  if (has_log_terms_) throw std::logic_error("ModelProgram::MakeProblem: a program with log terms is not least squares");
  ceres::Problem::Options opts;
  opts.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  opts.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  auto problem = std::make_unique<ceres::Problem>(opts);
  for (const ParameterBlock& b : blocks_) {
    problem->AddParameterBlock(x + b.offset, b.size);
    for (int i = 0; i < b.size; ++i) {
      if (std::isfinite(b.lower[i])) problem->SetParameterLowerBound(x + b.offset, i, b.lower[i]);
      if (std::isfinite(b.upper[i])) problem->SetParameterUpperBound(x + b.offset, i, b.upper[i]);
    }
    if (b.constant || static_cast<int>(b.constant_elements.size()) == b.size) {
      problem->SetParameterBlockConstant(x + b.offset);
    } else if (!b.constant_elements.empty()) {
      problem->SetManifold(x + b.offset, new ceres::SubsetManifold(b.size, b.constant_elements));
    }
  }
  std::vector<double*> ptrs;
  for (const ResidualTerm& t : terms_) {
    ptrs.clear();
    for (int bi : t.blocks) ptrs.push_back(x + blocks_[bi].offset);
    problem->AddResidualBlock(t.cost.get(), nullptr, ptrs);
  }
  return problem;
}

std::vector<int> PosteriorTerms(const ModelProgram& program) {
  std::vector<int> terms;
  for (size_t k = 0; k < program.terms().size(); ++k)
    if (program.terms()[k].kind != ResidualTerm::kMapOnly) terms.push_back(static_cast<int>(k));
  return terms;
}

}  // namespace ste::model
