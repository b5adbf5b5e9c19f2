// The record of a run's output files: stale files of an earlier run are
// removed, foreign files refused unless forced.
#include "ste/io/output_record.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "ste/io/errors.h"

namespace ste::io {
namespace {
namespace fs = std::filesystem;

class OutputRecordTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ste_output_record_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Writes a file (as a tool would) and returns its path.
  std::string Put(const std::string& rel) {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << rel;
    return p.string();
  }
  bool Has(const std::string& rel) const { return fs::exists(dir_ / rel); }
  // One run of a tool writing `files`.
  void Run(const std::vector<std::string>& files, const std::string& tool = "ste_fit", bool force = false) {
    OutputRecord r(dir_.string(), tool, force);
    for (const auto& f : files) r.Add(Put(f));
    r.Finish();
  }
  fs::path dir_;
};

TEST_F(OutputRecordTest, ALaterRunRemovesTheFilesItDoesNotWriteAgain) {
  Run({"summary.json", "draws_1.csv", "draws_2.csv", "draws_3.csv", "draws_4.csv"});
  EXPECT_TRUE(Has("draws_4.csv"));
  Run({"summary.json", "draws_1.csv", "draws_2.csv"});
  EXPECT_TRUE(Has("summary.json"));
  EXPECT_TRUE(Has("draws_2.csv"));
  EXPECT_FALSE(Has("draws_3.csv"));
  EXPECT_FALSE(Has("draws_4.csv"));
  EXPECT_TRUE(Has(OutputRecord::kFileName));
}

TEST_F(OutputRecordTest, ARunThatWritesNothingLeavesTheDirectoryAsItWas) {
  {
    OutputRecord r(dir_.string(), "ste_fit", false);
    r.Finish();
  }
  EXPECT_FALSE(fs::exists(dir_));
  Run({"summary.json", "draws_1.csv"});
  OutputRecord r(dir_.string(), "ste_fit", false);
  r.Finish();
  EXPECT_TRUE(Has("summary.json"));
  EXPECT_TRUE(Has("draws_1.csv"));
}

TEST_F(OutputRecordTest, SubdirectoriesOfAnEarlierRunGoWithTheirFiles) {
  Run({"A320/summary.json", "B738/summary.json", "drag_polar_table.csv"});
  Run({"summary.json", "drag_polar_table.csv"});
  EXPECT_FALSE(fs::exists(dir_ / "A320"));
  EXPECT_FALSE(fs::exists(dir_ / "B738"));
  EXPECT_TRUE(Has("summary.json"));
}

TEST_F(OutputRecordTest, ForeignFilesAreRefusedUnlessForcedAndThenKept) {
  Put("notes.txt");
  try {
    OutputRecord r(dir_.string(), "ste_fit", false);
    FAIL() << "no error for a directory holding notes.txt";
  } catch (const DataError& e) {
    EXPECT_EQ(e.exit_code(), kExitCantCreate);
    EXPECT_NE(std::string(e.what()).find("notes.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  OutputRecord r(dir_.string(), "ste_fit", true);
  ASSERT_EQ(r.foreign().size(), 1u);
  EXPECT_EQ(r.foreign()[0], "notes.txt");
  r.Add(Put("summary.json"));
  r.Finish();
  EXPECT_TRUE(Has("notes.txt"));
}

TEST_F(OutputRecordTest, AnotherToolsOutputsAreForeign) {
  Run({"truth.json", "manifest.csv"}, "ste_sim");
  EXPECT_THROW(OutputRecord(dir_.string(), "ste_fit", false), DataError);
  EXPECT_NO_THROW(OutputRecord(dir_.string(), "ste_sim", false));
}

TEST_F(OutputRecordTest, ARunThatStopsBeforeFinishLeavesEveryFileKnown) {
  Run({"summary.json", "draws_1.csv", "draws_2.csv"});
  {
    OutputRecord r(dir_.string(), "ste_fit", false);
    r.Add(Put("steps.csv"));  // stops here: no Finish()
  }
  OutputRecord again(dir_.string(), "ste_fit", false);  // no foreign file: steps.csv is recorded
  again.Add(Put("summary.json"));
  again.Finish();
  EXPECT_FALSE(Has("steps.csv"));
  EXPECT_FALSE(Has("draws_1.csv"));
}

TEST_F(OutputRecordTest, TemporariesOfAKilledRunAreRemoved) {
  Run({"summary.json"});
  Put("summary.json.tmp.4242");
  OutputRecord r(dir_.string(), "ste_fit", false);
  EXPECT_TRUE(r.foreign().empty());
  r.Add(Put("summary.json"));
  r.Finish();
  EXPECT_FALSE(Has("summary.json.tmp.4242"));
  EXPECT_TRUE(Has("summary.json"));
}

TEST_F(OutputRecordTest, ANestedRunsDirectoryIsLeftAlone) {
  Run({"truth.json", "A320_sim1_0.csv"}, "ste_sim");
  fs::path nested = dir_;
  dir_ = nested / "fit";
  Run({"summary.json"});  // ste_fit's record in sim/fit
  dir_ = nested;
  OutputRecord r(dir_.string(), "ste_sim", false);  // sim/fit is another run's: not foreign
  EXPECT_TRUE(r.foreign().empty());
  r.Add(Put("truth.json"));
  r.Finish();
  EXPECT_TRUE(Has("fit/summary.json"));
  EXPECT_FALSE(Has("A320_sim1_0.csv"));
}

TEST_F(OutputRecordTest, PathsOutsideTheDirectoryAreNotRecorded) {
  OutputRecord r((dir_ / "out").string(), "ste_fit", false);
  r.Add(Put("elsewhere.yml"));
  r.Add(Put("out/summary.json"));
  r.Finish();
  std::ifstream in(dir_ / "out" / OutputRecord::kFileName);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\nsummary.json\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("elsewhere"), std::string::npos) << text;
}

}  // namespace
}  // namespace ste::io
