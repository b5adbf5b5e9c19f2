// ste_gap's JSON files hold file names and notes from the input: bytes that are not UTF-8
// become U+FFFD instead of stopping the run at serialisation (nlohmann type_error 316).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "ste/gap/report.h"

namespace ste::gap {
namespace {

const std::string kBad = "u/fl\xFF.csv";                      // a file name in Latin-1 or broken
const std::string kShown = "u/fl\xEF\xBF\xBD.csv";            // with U+FFFD written out by hand

TEST(GapReportUtf8, EveryInputTextIsValidInGapJson) {
  GapReport r;
  r.typecode = "A3\xFF" "19";
  r.flight_names = {kBad};
  r.notes = {{NoteCode::kReferencePolar, "note about " + kBad, kBad}};
  WhereEntry w;
  w.dimension = "flight";
  w.range = kBad;
  r.where = {w};
  Candidate c;
  c.effect = "wind";
  c.note = "note about " + kBad;
  r.candidates = {c};
  WindCheck wc;
  wc.file = kBad;
  wc.note = kBad;
  r.wind_checks = {wc};
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(GapJson(r)));
  EXPECT_EQ(j["files"][0], kShown);
  EXPECT_EQ(j["where"][0]["range"], kShown);
  EXPECT_EQ(j["wind_check"][0]["file"], kShown);
  EXPECT_EQ(j["candidates"][0]["note"], "note about " + kShown);
  EXPECT_EQ(j["verdict"]["notes"][0]["message"], "note about " + kShown);
  EXPECT_EQ(j["verdict"]["notes"][0]["subject"], kShown);
  EXPECT_EQ(j["verdict"]["notes"][0]["code"], "reference_polar");
}

TEST(GapReportUtf8, EveryInputTextIsValidInHoldoutJson) {
  HoldoutResult h;
  h.typecode = "A319";
  HoldoutFold f;
  f.train = {kBad};
  f.test = {kBad};
  h.folds = {f};
  HoldoutFlight w;
  w.file = kBad;
  h.withheld = {w};
  h.notes = {{NoteCode::kSelectionUnstable, kBad}};
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(HoldoutJson(h)));
  EXPECT_EQ(j["folds"][0]["train"][0], kShown);
  EXPECT_EQ(j["folds"][0]["test"][0], kShown);
  EXPECT_EQ(j["withheld"][0]["file"], kShown);
  EXPECT_EQ(j["notes"][0]["message"], kShown);
  EXPECT_EQ(j["notes"][0]["code"], "selection_unstable");
}

}  // namespace
}  // namespace ste::gap
