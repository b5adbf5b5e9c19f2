// Trajectory files read from gzip (.csv.gz): the same rows as the plain file;
// a damaged, truncated or mislabelled .gz is an unreadable input naming the file.
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ste/io/manifest.h"
#include "ste/io/trajectory_csv.h"
#include "test_util.h"

namespace ste::io {
namespace {
namespace fs = std::filesystem;

class GzipInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ste_gzip_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ifstream in(test::SourcePath("data/examples/B744_7c4779_202007220528_climb.csv"), std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    text_ = s.str();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Compresses `text` into dir_/name with zlib's own gzip writer.
  std::string WriteGzip(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    gzFile f = gzopen(p.c_str(), "wb");
    EXPECT_NE(f, nullptr);
    EXPECT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
    gzclose(f);
    return p;
  }
  std::string ReadBytes(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string WriteBytes(const std::string& name, const std::string& bytes) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  void ExpectUnreadable(const std::string& path, const std::string& reason) {
    try {
      ReadTrajectoryCsv(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const DataError& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kNoInput) << e.what();
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
  std::string text_;
};

TEST_F(GzipInputTest, SameRowsAsThePlainFile) {
  const auto plain = ReadTrajectoryCsvFromString(text_, "plain.csv");
  const std::string gz = WriteGzip("flight.csv.gz", text_);
  const auto packed = ReadTrajectoryCsv(gz);
  EXPECT_EQ(packed.file, gz);
  ASSERT_EQ(packed.time_s.size(), plain.time_s.size());
  ASSERT_GT(packed.time_s.size(), 10u);
  EXPECT_EQ(packed.time_s, plain.time_s);
  EXPECT_EQ(packed.altitude_m, plain.altitude_m);
  EXPECT_EQ(packed.groundspeed_mps, plain.groundspeed_mps);
  EXPECT_EQ(packed.typecode, plain.typecode);
}

TEST_F(GzipInputTest, UpperCaseEndingIsGzipToo) {
  const auto packed = ReadTrajectoryCsv(WriteGzip("FLIGHT.CSV.GZ", text_));
  EXPECT_EQ(packed.time_s.size(), ReadTrajectoryCsvFromString(text_, "x").time_s.size());
}

TEST_F(GzipInputTest, TruncatedFileIsUnreadable) {
  const std::string whole = ReadBytes(WriteGzip("whole.csv.gz", text_));
  ASSERT_GT(whole.size(), 200u);
  ExpectUnreadable(WriteBytes("cut.csv.gz", whole.substr(0, whole.size() / 2)), "gzip");
}

TEST_F(GzipInputTest, DamagedDataIsUnreadable) {
  std::string bytes = ReadBytes(WriteGzip("whole.csv.gz", text_));
  // Past the 10-byte header, into the deflate data: flip bits in a run of bytes.
  for (size_t i = 40; i < 60; ++i) bytes[i] = static_cast<char>(bytes[i] ^ 0x5a);
  ExpectUnreadable(WriteBytes("damaged.csv.gz", bytes), "gzip");
}

TEST_F(GzipInputTest, PlainTextNamedGzIsUnreadable) {
  ExpectUnreadable(WriteBytes("plain.csv.gz", text_), "not gzip-compressed");
}

TEST_F(GzipInputTest, GzipNamedCsvSaysSo) {
  const std::string bytes = ReadBytes(WriteGzip("x.csv.gz", text_));
  try {
    ReadTrajectoryCsv(WriteBytes("packed.csv", bytes));
    ADD_FAILURE() << "read gzip bytes as CSV";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("gzip-compressed"), std::string::npos) << e.what();
  }
}

TEST_F(GzipInputTest, DirectoriesListCompressedFiles) {
  WriteGzip("b.csv.gz", text_);
  WriteBytes("a.csv", text_);
  WriteBytes("notes.txt", "not a trajectory\n");
  WriteGzip("c.txt.gz", text_);
  const auto files = ListInputs({dir_.string()});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(fs::path(files[0].path).filename(), "a.csv");
  EXPECT_EQ(fs::path(files[1].path).filename(), "b.csv.gz");
}

TEST(StdinInput, DashStandsForStandardInput) {
  EXPECT_EQ(InputName("-"), "<stdin>");
  EXPECT_EQ(InputName("a.csv"), "a.csv");
  const auto files = ListInputs({"-", "-"});
  ASSERT_EQ(files.size(), 1u);  // standard input is read once
  EXPECT_EQ(files[0].path, "-");
}

}  // namespace
}  // namespace ste::io
