// A model as data: parameter blocks in one flat vector, and residual terms
// (ceres::CostFunction over some of those blocks). The negative log density is
// 0.5 * sum of squared residuals (+ const); bounds live on the blocks.
//
// One program feeds both the Ceres MAP (MakeProblem) and the sampler
// (CostAndGradient evaluates the same cost functions with their block-sized
// Jets), so the physics has one source of truth.
#pragma once

#include <ceres/ceres.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace ste::model {

struct ParameterBlock {
  std::string name;  // e.g. "polar", "mass.2", "state.1.37" (flights and steps from 1)
  int offset = 0;    // into the flat vector
  int size = 0;
  std::vector<double> lower, upper;  // per element; +-inf when unbounded
  bool constant = false;             // held at its value by the MAP solve (MakeProblem)
  std::vector<int> constant_elements;  // elements held at their values (a subset manifold)
};

struct ResidualTerm {
  std::shared_ptr<ceres::CostFunction> cost;
  std::vector<int> blocks;  // indices into ModelProgram::blocks, in the functor's order
  int flight = -1;          // flight the term belongs to (-1: shared)
  int step = -1;            // time step within the flight (-1: none)
  // kLogTerm: a one-residual term whose value r is added to the cost as is
  // (not 0.5 r^2): the log-Jacobian of a change of variables. Such programs
  // serve the sampler only; MakeProblem rejects them.
  // kMapOnly: part of the MAP objective but not of the posterior density (the
  // Laplace volume of the latent states, which makes the joint mode approximate
  // the marginal mode of C_D0, e and the masses); the sampler leaves it out.
  enum Kind { kDragCoefficient, kObservation, kSmoothness, kPrior, kLogTerm, kMapOnly } kind = kPrior;
  // What a kObservation term observes: the misfit per observation channel
  // (gap/misfit.h) is read from it. kPaperState: the paper model's six states.
  enum Observes { kNothing, kAltitudeAndSpeed, kVerticalRate, kGroundspeed, kPaperState } observes = kNothing;
};

class ModelProgram;
// Indices of the terms of the posterior density: all but kMapOnly.
std::vector<int> PosteriorTerms(const ModelProgram& program);

class ModelProgram {
 public:
  // Adds a block and returns its index; initial values are appended to initial().
  int AddBlock(const std::string& name, const std::vector<double>& initial);
  void SetBounds(int block, int element, double lower, double upper);
  // Holds a block at its value in the MAP (e.g. globals fixed from a training fit).
  void SetConstant(int block, bool constant = true) { blocks_.at(block).constant = constant; }
  // Holds one element of a block at its value in the MAP (e.g. e for a
  // conditional mode); the block's other elements stay free.
  void SetElementConstant(int block, int element);
  void AddTerm(ceres::CostFunction* cost, std::vector<int> blocks, ResidualTerm::Kind kind, int flight = -1,
               int step = -1, ResidualTerm::Observes observes = ResidualTerm::kNothing);

  int num_parameters() const { return static_cast<int>(initial_.size()); }
  const std::vector<ParameterBlock>& blocks() const { return blocks_; }
  const std::vector<ResidualTerm>& terms() const { return terms_; }
  const std::vector<double>& initial() const { return initial_; }
  std::vector<double>& mutable_initial() { return initial_; }
  const ParameterBlock& block(int i) const { return blocks_[i]; }
  int max_residuals_per_term() const { return max_residuals_; }
  int max_blocks_per_term() const { return max_blocks_; }

  // 0.5 * sum r^2 at x. Returns false if any term cannot be evaluated.
  bool Cost(const double* x, double* cost) const;
  // Cost and its gradient d cost / d x (grad has num_parameters() entries).
  bool CostAndGradient(const double* x, double* cost, double* grad) const;
  // Adds the cost and gradient of the listed terms only to *cost and grad (grad
  // may be null for the cost alone).
  bool AccumulateTerms(const double* x, const std::vector<int>& terms, double* cost, double* grad) const;
  // Residuals of one term at x (size = term's num_residuals).
  bool TermResiduals(int term, const double* x, double* residuals) const;

  bool has_log_terms() const { return has_log_terms_; }

  // A Ceres problem whose parameter blocks point into x (which must outlive it).
  // Cost functions are shared, not owned, by the problem.
  // @throw std::logic_error if the program has log terms (not a least-squares problem).
  std::unique_ptr<ceres::Problem> MakeProblem(double* x) const;

 private:
  std::vector<ParameterBlock> blocks_;
  std::vector<ResidualTerm> terms_;
  std::vector<double> initial_;
  int max_residuals_ = 0;
  int max_blocks_ = 0;  // a term may have any number of blocks; buffers are sized by this
  int max_block_size_ = 0;
  bool has_log_terms_ = false;
};

}  // namespace ste::model
