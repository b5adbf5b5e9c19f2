// Every finding code has its own stable snake_case name (what summary.json
// writes and programs decide on); Contains and Messages keep the order.
#include "ste/fit/finding.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cctype>
#include <fstream>
#include <set>
#include <string>

#include "test_util.h"

namespace ste::fit {
namespace {

TEST(Finding, EveryCodeHasItsOwnSnakeCaseName) {
  std::set<std::string> names;
  const int last = static_cast<int>(FindingCode::kInterrupted);
  for (int c = 0; c <= last; ++c) {
    const std::string name = ToString(static_cast<FindingCode>(c));
    EXPECT_NE(name, "unknown") << "code " << c;
    for (char ch : name) EXPECT_TRUE(std::islower(static_cast<unsigned char>(ch)) || ch == '_' || std::isdigit(ch)) << name;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(last + 1));
}

// The schema of summary.json lists exactly the codes the library writes.
TEST(Finding, TheSummarySchemaListsEveryCode) {
  std::ifstream in(test::SourcePath("docs/schemas/summary.schema.json"));
  ASSERT_TRUE(in) << "docs/schemas/summary.schema.json";
  const nlohmann::json schema = nlohmann::json::parse(in);
  std::set<std::string> listed;
  for (const auto& c : schema.at("properties").at("findings").at("items").at("properties").at("code").at("enum"))
    listed.insert(c.get<std::string>());
  std::set<std::string> written;
  for (int c = 0; c <= static_cast<int>(FindingCode::kInterrupted); ++c)
    written.insert(ToString(static_cast<FindingCode>(c)));
  EXPECT_EQ(listed, written);
}

// The severities as documented: an error is a result that is no fit of the
// data, a note a limit of what the data say; the schema lists the three.
TEST(Finding, SeveritiesFollowWhatTheCodeMeansForTheResult) {
  for (FindingCode c : {FindingCode::kStartNotEvaluable, FindingCode::kNoUsableSolution, FindingCode::kCostAbsurd,
                        FindingCode::kLastPointNotEvaluable, FindingCode::kChainFailed})
    EXPECT_EQ(SeverityOf(c), Severity::kError) << ToString(c);
  for (FindingCode c : {FindingCode::kRhatHigh, FindingCode::kEssBulkLow, FindingCode::kDivergences,
                        FindingCode::kSolverNotConverged, FindingCode::kCd0PiledAtZero})
    EXPECT_EQ(SeverityOf(c), Severity::kWarning) << ToString(c);
  EXPECT_EQ(SeverityOf(FindingCode::kEOnPriorBound), Severity::kNote);
  std::ifstream in(test::SourcePath("docs/schemas/summary.schema.json"));
  const nlohmann::json schema = nlohmann::json::parse(in);
  std::set<std::string> listed, written;
  for (const auto& c : schema.at("properties").at("findings").at("items").at("properties").at("severity").at("enum"))
    listed.insert(c.get<std::string>());
  for (Severity s : {Severity::kNote, Severity::kWarning, Severity::kError}) written.insert(ToString(s));
  EXPECT_EQ(listed, written);
}

TEST(Finding, ContainsAndMessages) {
  const std::vector<Finding> f = {{FindingCode::kDivergences, "3 divergent transitions"},
                                  {FindingCode::kEssBulkLow, "cd0: bulk ESS 120 < 400"}};
  EXPECT_TRUE(Contains(f, FindingCode::kEssBulkLow));
  EXPECT_FALSE(Contains(f, FindingCode::kEPiledAtBound));
  EXPECT_EQ(Messages(f), (std::vector<std::string>{"3 divergent transitions", "cd0: bulk ESS 120 < 400"}));
}

}  // namespace
}  // namespace ste::fit
