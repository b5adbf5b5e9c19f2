// The blind check of the diagnosis (`ste_gap --validate`): flight sets are
// simulated with one effect each (random type, magnitude and seed) or none,
// diagnosed without being told which, and the diagnosed effect is compared
// with the true one: confusion matrix, gap shrink, and the C_D0 bias before
// and after adding the diagnosed effect.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ste/gap/diagnose.h"

namespace ste::gap {

struct ValidateOptions {
  std::vector<std::string> types = {"A320", "B738", "B744", "E190"};
  // Effects simulated (ste_sim's vocabulary; compressibility has no simulator
  // counterpart in a 3,000-10,000 ft climb) plus "none".
  std::vector<std::string> effects = {"none", "wind", "temperature", "derate", "bank", "config", "fuelburn", "lag"};
  int sets_per_effect = 6;  // spread over the types
  int flights_per_set = 5;
  uint64_t seed = 1;
  GapOptions gap;
};

struct ValidationCase {
  std::string type, truth, magnitude;  // true effect and its simulated magnitude
  std::vector<std::string> verdict;
  bool gap_significant = false;
  double gap_before = 0, gap_after = 0, shrink = 0;
  double true_cd0 = 0, cd0_before = 0, cd0_after = 0;
  double seconds = 0;
};

struct ValidationResult {
  std::vector<ValidationCase> cases;
  std::map<std::string, std::map<std::string, int>> confusion;  // truth -> top-1 verdict -> count
  double seconds = 0;
};

ValidationResult RunValidation(const ValidateOptions& o);
std::string ValidationJson(const ValidationResult& r);
std::string ValidationMarkdown(const ValidationResult& r);

}  // namespace ste::gap
