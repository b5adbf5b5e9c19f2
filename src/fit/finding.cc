#include "ste/fit/finding.h"

#include <algorithm>

namespace ste::fit {

const char* ToString(FindingCode code) {
  switch (code) {
    case FindingCode::kStartNotEvaluable: return "start_not_evaluable";
    case FindingCode::kSigmaCdAtFloor: return "sigma_cd_at_floor";
    case FindingCode::kNoUsableSolution: return "no_usable_solution";
    case FindingCode::kSolverNotConverged: return "solver_not_converged";
    case FindingCode::kCostAbsurd: return "cost_absurd";
    case FindingCode::kLastPointNotEvaluable: return "last_point_not_evaluable";
    case FindingCode::kEOnPriorBound: return "e_on_prior_bound";
    case FindingCode::kLaplaceFailed: return "laplace_failed";
    case FindingCode::kLowCd0UncalibratedThrust: return "low_cd0_uncalibrated_thrust";
    case FindingCode::kHighClimbUnmodelled: return "high_climb_unmodelled";
    case FindingCode::kSampledLevelWithDescents: return "sampled_level_with_descents";
    case FindingCode::kRhatHigh: return "rhat_high";
    case FindingCode::kRhatUnavailable: return "rhat_unavailable";
    case FindingCode::kEssBulkLow: return "ess_bulk_low";
    case FindingCode::kEssTailLow: return "ess_tail_low";
    case FindingCode::kEbfmiLow: return "ebfmi_low";
    case FindingCode::kChainFailed: return "chain_failed";
    case FindingCode::kDivergences: return "divergences";
    case FindingCode::kMaxTreeDepth: return "max_tree_depth";
    case FindingCode::kEPiledAtBound: return "e_piled_at_bound";
    case FindingCode::kCd0PiledAtZero: return "cd0_piled_at_zero";
    case FindingCode::kMassPiledAtBound: return "mass_piled_at_bound";
    case FindingCode::kInterrupted: return "interrupted";
  }
  return "unknown";
}

const char* ToString(Severity s) {
  switch (s) {
    case Severity::kNote: return "note";
    case Severity::kWarning: return "warning";
    case Severity::kError: return "error";
  }
  return "unknown";
}

Severity SeverityOf(FindingCode code) {
  switch (code) {
    case FindingCode::kStartNotEvaluable:
    case FindingCode::kNoUsableSolution:
    case FindingCode::kCostAbsurd:
    case FindingCode::kLastPointNotEvaluable:
    case FindingCode::kChainFailed: return Severity::kError;
    case FindingCode::kSigmaCdAtFloor:
    case FindingCode::kSolverNotConverged:
    case FindingCode::kLaplaceFailed:
    case FindingCode::kLowCd0UncalibratedThrust:
    case FindingCode::kHighClimbUnmodelled:
    case FindingCode::kSampledLevelWithDescents:
    case FindingCode::kRhatHigh:
    case FindingCode::kRhatUnavailable:
    case FindingCode::kEssBulkLow:
    case FindingCode::kEssTailLow:
    case FindingCode::kEbfmiLow:
    case FindingCode::kDivergences:
    case FindingCode::kCd0PiledAtZero:
    case FindingCode::kMassPiledAtBound:
    case FindingCode::kInterrupted: return Severity::kWarning;
    case FindingCode::kEOnPriorBound:
    case FindingCode::kMaxTreeDepth:
    case FindingCode::kEPiledAtBound: return Severity::kNote;
  }
  return Severity::kWarning;
}

std::vector<std::string> Messages(const std::vector<Finding>& findings) {
  std::vector<std::string> out;
  out.reserve(findings.size());
  for (const Finding& f : findings) out.push_back(f.message);
  return out;
}

}  // namespace ste::fit
