// A run's output directory: stale files of an earlier run are removed,
// foreign files refused unless forced, the set appears whole or not at all,
// and one run at a time writes into it.
#include "ste/io/output_directory.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "ste/io/errors.h"

namespace ste::io {
namespace {
namespace fs = std::filesystem;

class OutputDirectoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ste_output_directory_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Writes a file directly into the directory (as a user would) and returns its path.
  std::string Put(const std::string& rel) {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << rel;
    return p.string();
  }
  // Writes a file of a run (into its staging directory, as a tool does).
  static void Write(const OutputDirectory& out, const std::string& final_path, const std::string& text = "x") {
    std::ofstream(out.Path(final_path)) << text;
  }
  bool Has(const std::string& rel) const { return fs::exists(dir_ / rel); }
  // One run of a tool writing `files`.
  void Run(const std::vector<std::string>& files, const std::string& tool = "ste_fit", bool force = false) {
    OutputDirectory r(dir_.string(), tool, force);
    for (const auto& f : files) Write(r, (dir_ / f).string(), f);
    r.Commit();
  }
  fs::path dir_;
};

TEST_F(OutputDirectoryTest, ALaterRunRemovesTheFilesItDoesNotWriteAgain) {
  Run({"summary.json", "draws_1.csv", "draws_2.csv", "draws_3.csv", "draws_4.csv"});
  EXPECT_TRUE(Has("draws_4.csv"));
  Run({"summary.json", "draws_1.csv", "draws_2.csv"});
  EXPECT_TRUE(Has("summary.json"));
  EXPECT_TRUE(Has("draws_2.csv"));
  EXPECT_FALSE(Has("draws_3.csv"));
  EXPECT_FALSE(Has("draws_4.csv"));
  EXPECT_TRUE(Has(OutputDirectory::kRecordName));
}

TEST_F(OutputDirectoryTest, ARunThatWritesNothingLeavesTheDirectoryAsItWas) {
  {
    OutputDirectory r(dir_.string(), "ste_fit", false);
    r.Commit();
  }
  EXPECT_FALSE(fs::exists(dir_));
  Run({"summary.json", "draws_1.csv"});
  OutputDirectory r(dir_.string(), "ste_fit", false);
  r.Commit();
  EXPECT_TRUE(Has("summary.json"));
  EXPECT_TRUE(Has("draws_1.csv"));
}

TEST_F(OutputDirectoryTest, SubdirectoriesOfAnEarlierRunGoWithTheirFiles) {
  Run({"A320/summary.json", "B738/summary.json", "drag_polar_table.csv"});
  Run({"summary.json", "drag_polar_table.csv"});
  EXPECT_FALSE(fs::exists(dir_ / "A320"));
  EXPECT_FALSE(fs::exists(dir_ / "B738"));
  EXPECT_TRUE(Has("summary.json"));
}

TEST_F(OutputDirectoryTest, ForeignFilesAreRefusedUnlessForcedAndThenKept) {
  Put("notes.txt");
  try {
    OutputDirectory r(dir_.string(), "ste_fit", false);
    FAIL() << "no error for a directory holding notes.txt";
  } catch (const DataError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kCantCreate);
    EXPECT_NE(std::string(e.what()).find("notes.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  OutputDirectory r(dir_.string(), "ste_fit", true);
  ASSERT_EQ(r.foreign().size(), 1u);
  EXPECT_EQ(r.foreign()[0], "notes.txt");
  Write(r, (dir_ / "summary.json").string());
  r.Commit();
  EXPECT_TRUE(Has("notes.txt"));
}

TEST_F(OutputDirectoryTest, AnotherToolsOutputsAreForeign) {
  Run({"truth.json", "manifest.csv"}, "ste_sim");
  EXPECT_THROW(OutputDirectory(dir_.string(), "ste_fit", false), DataError);
  EXPECT_NO_THROW(OutputDirectory(dir_.string(), "ste_sim", false));
}

TEST_F(OutputDirectoryTest, ARunThatFailsBeforeCommitLeavesTheEarlierSetAsItWas) {
  Run({"summary.json", "draws_1.csv", "draws_2.csv"});
  {
    OutputDirectory r(dir_.string(), "ste_fit", false);
    Write(r, (dir_ / "steps.csv").string());
    Write(r, (dir_ / "summary.json").string(), "new");  // stops here (an error): no Commit()
  }
  EXPECT_TRUE(Has("draws_1.csv"));
  EXPECT_TRUE(Has("draws_2.csv"));
  EXPECT_FALSE(Has("steps.csv"));
  std::ifstream in(dir_ / "summary.json");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "summary.json");  // the earlier run's file, not the new one
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_NE(e.path().filename().string().rfind(OutputDirectory::kStagingPrefix, 0), 0u) << e.path();
}

TEST_F(OutputDirectoryTest, AFailedFirstRunLeavesNoDirectory) {
  {
    OutputDirectory r(dir_.string(), "ste_fit", false);
    Write(r, (dir_ / "A320/summary.json").string());
  }
  EXPECT_FALSE(fs::exists(dir_));
}

TEST_F(OutputDirectoryTest, ASecondRunIntoTheSameDirectoryIsRefusedWhileTheFirstHoldsIt) {
  OutputDirectory first(dir_.string(), "ste_fit", false);
  try {
    OutputDirectory second(dir_.string(), "ste_fit", false);
    FAIL() << "a second run was let into a directory another run holds";
  } catch (const DataError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kCantCreate);
    EXPECT_NE(std::string(e.what()).find("another run"), std::string::npos) << e.what();
  }
  Write(first, (dir_ / "summary.json").string());
  first.Commit();
  EXPECT_TRUE(Has("summary.json"));
}

TEST_F(OutputDirectoryTest, AKilledRunsStagingDirectoryIsRemovedByTheNextRun) {
  Run({"summary.json"});
  Put(std::string(OutputDirectory::kStagingPrefix) + "999999/summary.json");  // a SIGKILLed run's
  OutputDirectory r(dir_.string(), "ste_fit", false);
  EXPECT_TRUE(r.foreign().empty());
  EXPECT_FALSE(fs::exists(dir_ / (std::string(OutputDirectory::kStagingPrefix) + "999999")));
  Write(r, (dir_ / "summary.json").string());
  r.Commit();
  EXPECT_TRUE(Has("summary.json"));
}

TEST_F(OutputDirectoryTest, StagedPathsMapBackToTheirFinalNames) {
  OutputDirectory r(dir_.string(), "ste_fit", false);
  const std::string staged = r.Path((dir_ / "B738/steps.csv").string());
  EXPECT_NE(staged, (dir_ / "B738/steps.csv").string());
  EXPECT_TRUE(fs::is_directory(fs::path(staged).parent_path()));
  EXPECT_EQ(fs::path(r.FinalPath(staged)), dir_ / "B738/steps.csv");
  const std::string elsewhere = (dir_.parent_path() / "elsewhere.yml").string();
  EXPECT_EQ(r.Path(elsewhere), elsewhere);
  EXPECT_EQ(fs::path(r.Directory(dir_.string())), fs::path(staged).parent_path().parent_path());
}

TEST_F(OutputDirectoryTest, TemporariesOfAKilledRunAreRemoved) {
  Run({"summary.json"});
  Put("summary.json.tmp.4242");
  OutputDirectory r(dir_.string(), "ste_fit", false);
  EXPECT_TRUE(r.foreign().empty());
  Write(r, (dir_ / "summary.json").string());
  r.Commit();
  EXPECT_FALSE(Has("summary.json.tmp.4242"));
  EXPECT_TRUE(Has("summary.json"));
}

TEST_F(OutputDirectoryTest, ANestedRunsDirectoryIsLeftAlone) {
  Run({"truth.json", "A320_sim1_0.csv"}, "ste_sim");
  fs::path nested = dir_;
  dir_ = nested / "fit";
  Run({"summary.json"});  // ste_fit's record in sim/fit
  dir_ = nested;
  OutputDirectory r(dir_.string(), "ste_sim", false);  // sim/fit is another run's: not foreign
  EXPECT_TRUE(r.foreign().empty());
  Write(r, (dir_ / "truth.json").string());
  r.Commit();
  EXPECT_TRUE(Has("fit/summary.json"));
  EXPECT_FALSE(Has("A320_sim1_0.csv"));
}

TEST_F(OutputDirectoryTest, PathsOutsideTheDirectoryAreNotRecorded) {
  OutputDirectory r((dir_ / "out").string(), "ste_fit", false);
  std::ofstream(r.Path((dir_ / "elsewhere.yml").string())) << "x";
  Write(r, (dir_ / "out/summary.json").string());
  r.Commit();
  EXPECT_TRUE(Has("elsewhere.yml"));
  std::ifstream in(dir_ / "out" / OutputDirectory::kRecordName);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\nsummary.json\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("elsewhere"), std::string::npos) << text;
}

}  // namespace
}  // namespace ste::io
