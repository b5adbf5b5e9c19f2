// Manifest reader and input-list expansion.
#include "ste/io/manifest.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace ste::io {
namespace {
namespace fs = std::filesystem;

// A scratch folder removed at the end of each test.
class ManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ste_manifest_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

TEST_F(ManifestTest, RealManifestResolvesEveryFile) {
  const std::string m = test::SourcePath("test/data/real/manifest.csv");
  ASSERT_TRUE(IsManifest(m));
  const auto entries = ReadManifest(m);
  // One entry per data line of the manifest (the notes column holds quoted commas).
  std::ifstream in(m);
  std::string l;
  size_t lines = 0;
  while (std::getline(in, l)) ++lines;
  ASSERT_EQ(entries.size(), lines - 1);
  for (const auto& e : entries) {
    EXPECT_TRUE(fs::is_regular_file(e.path)) << e.path;
    EXPECT_FALSE(e.typecode.empty()) << e.path;
    EXPECT_EQ(fs::path(e.path).filename().string().substr(0, e.typecode.size()), e.typecode);
  }
  EXPECT_EQ(entries.front().line, 2);
  EXPECT_EQ(entries.front().typecode, "A321");
}

TEST_F(ManifestTest, MissingFileNamesTheLine) {
  Write("a.csv", "timestamp,altitude,groundspeed\n1,1000,200\n");
  const std::string m = Write("list.csv", "flight,file,typecode\nx,a.csv,B738\ny,missing.csv,B738\n");
  try {
    ReadManifest(m);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), 2);
    EXPECT_EQ(e.kind(), ErrorKind::kNoInput);
    EXPECT_NE(std::string(e.what()).find(m + ":3:2: listed file '"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.csv' does not exist"), std::string::npos) << e.what();
  }
}

TEST_F(ManifestTest, NoFileColumn) {
  const std::string m = Write("list.csv", "path,typecode\na.csv,B738\n");
  try {
    ReadManifest(m);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.kind(), ErrorKind::kData);
    EXPECT_NE(std::string(e.what()).find("no 'file' column; columns found: path, typecode"), std::string::npos)
        << e.what();
  }
  try {
    ReadManifest((dir_ / "nope.csv").string());
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNoInput);
  }
}

TEST_F(ManifestTest, ListInputsExpandsDirectoriesAndManifests) {
  const std::string traj = "timestamp,altitude,groundspeed\n1,1000,200\n";
  Write("b.csv", traj);
  Write("a.csv", traj);
  Write("c.CSV", traj);
  Write("notes.txt", "x");
  Write("types.csv", "icao24,typecode\nabc,B738\n");
  fs::create_directories(dir_ / "sub");
  Write("sub/d.csv", traj);
  Write("index.csv", "file,typecode\nsub/d.csv,A320\nb.csv,B738\n");
  std::vector<std::string> notes;
  const auto list = ListInputs({dir_.string()}, &notes);
  std::vector<std::string> names;
  for (const auto& f : list) names.push_back(fs::path(f.path).filename().string());
  // Manifest entries first (manifest order), then the other trajectories by name; b.csv once.
  EXPECT_EQ(names, (std::vector<std::string>{"d.csv", "b.csv", "a.csv", "c.CSV"}));
  EXPECT_EQ(list[0].typecode, "A320");
  EXPECT_EQ(list[0].line, 2);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("types.csv: skipped"), std::string::npos);

  const auto direct = ListInputs({(dir_ / "a.csv").string(), (dir_ / "index.csv").string()});
  ASSERT_EQ(direct.size(), 3u);
  EXPECT_EQ(direct[0].line, 0);
  EXPECT_EQ(direct[1].source, (dir_ / "index.csv").string());

  EXPECT_THROW(ListInputs({(dir_ / "absent.csv").string()}), DataError);
}

TEST_F(ManifestTest, ListInputsOnRealFolderMatchesManifest) {
  const auto list = ListInputs({test::SourcePath("test/data/real")});
  const auto manifest = ReadManifest(test::SourcePath("test/data/real/manifest.csv"));
  EXPECT_EQ(list.size(), manifest.size());  // aircraft_types.csv skipped, nothing twice
}

}  // namespace
}  // namespace ste::io
