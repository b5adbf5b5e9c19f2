// Shared test helpers: paths to data, and one relative-tolerance rule.
#pragma once

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace ste::test {

inline std::string SourcePath(const std::string& rel) { return std::string(STE_SOURCE_DIR) + "/" + rel; }

// |actual - expected| <= rel * max(|expected|, floor). Zero expected values use
// the absolute floor; NaN never passes.
inline ::testing::AssertionResult NearRel(double actual, double expected, double rel, double floor = 1e-300) {
  if (std::isnan(actual) || std::isnan(expected))
    return ::testing::AssertionFailure() << "NaN: actual " << actual << ", expected " << expected;
  const double tol = rel * std::max(std::fabs(expected), floor);
  if (std::fabs(actual - expected) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "actual " << actual << " vs expected " << expected << " (rel err "
                                       << std::fabs(actual - expected) / std::max(std::fabs(expected), floor)
                                       << " > " << rel << ")";
}

}  // namespace ste::test
