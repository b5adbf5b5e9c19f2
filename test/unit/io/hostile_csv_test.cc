// The trajectory reader and the input lists on hostile input: quotes, bounds on what one file
// may make the reader do, files that are not regular, manifests pointing elsewhere, symbolic
// link loops, and first lines that must not be echoed.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ste/io/manifest.h"
#include "ste/io/trajectory_csv.h"

namespace ste::io {
namespace {
namespace fs = std::filesystem;

const char kHeader[] = "timestamp,callsign,typecode,altitude,groundspeed\n";

std::string Row(int i, const std::string& callsign = "AFR64JN", const std::string& type = "A319") {
  return std::to_string(1527693698 + i) + "," + callsign + "," + type + "," + std::to_string(3000 + 50 * i) + ",250\n";
}

std::string Rows(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += Row(i);
  return s;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

class HostileInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ste_hostile_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path dir_;
};

// ---------------------------------------------------------------- quotes

TEST(CsvQuotes, QuoteInsideAnUnquotedFieldIsALiteral) {
  std::string text = kHeader;
  for (int i = 0; i < 100; ++i) text += Row(i, i == 10 ? "AFR\"64" : "AFR64JN");
  const auto raw = ReadTrajectoryCsvFromString(text, "stray.csv");
  EXPECT_EQ(raw.size(), 100u);  // nothing swallowed
  EXPECT_TRUE(raw.dropped.empty());
  ASSERT_EQ(raw.line.size(), 100u);
  EXPECT_EQ(raw.line[11], 13);  // physical line of row 11
  EXPECT_EQ(raw.line.back(), 101);
}

TEST(CsvQuotes, AnOpenQuoteCostsOneRowNotTheRowsAfterIt) {
  // Row 10 opens a quote it never closes; row 60 holds a quote that would close it.
  std::string text = kHeader;
  for (int i = 0; i < 100; ++i) text += Row(i, i == 10 ? "\"AFR64" : i == 60 ? "X\"" : "AFR64JN");
  const auto raw = ReadTrajectoryCsvFromString(text, "open.csv");
  EXPECT_EQ(raw.size(), 99u);
  EXPECT_EQ(raw.dropped.CountOf("unterminated quote"), 1);
  EXPECT_EQ(raw.line.back(), 101);
  EXPECT_EQ(raw.line[10], 13);  // the row after the dropped one keeps its line number
}

TEST(CsvQuotes, QuotedFieldsStillParse) {
  std::string text = kHeader;
  for (int i = 0; i < 20; ++i) text += Row(i, "\"AFR, 64 \"\"JN\"\"\"");
  const auto raw = ReadTrajectoryCsvFromString(text, "q.csv");
  EXPECT_EQ(raw.size(), 20u);
  EXPECT_EQ(raw.callsign, "AFR, 64 \"JN\"");
}

TEST(CsvQuotes, QuotedFieldLengthIsBounded) {
  std::string text = kHeader;
  for (int i = 0; i < 20; ++i) text += Row(i, i == 5 ? "\"" + std::string(kMaxQuotedFieldBytes + 1, 'x') + "\"" : "A");
  const auto raw = ReadTrajectoryCsvFromString(text, "longquote.csv");
  EXPECT_EQ(raw.size(), 19u);
  EXPECT_EQ(raw.dropped.CountOf("quoted field too long"), 1);
}

TEST(CsvQuotes, ManifestQuotesMaySpanLinesButNotForever) {
  std::istringstream ok("a,\"two\nlines\",b\nnext\n");
  CsvRecordReader r(ok, ',');
  std::vector<std::string> f;
  ASSERT_TRUE(r.Next(&f));
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[1], "two\nlines");
  ASSERT_TRUE(r.Next(&f));
  EXPECT_EQ(r.line(), 3);  // physical line
  std::istringstream endless("a,\"" + std::string(3 * kMaxQuotedFieldBytes, 'x') + "\n");
  CsvRecordReader r2(endless, ',');
  ASSERT_TRUE(r2.Next(&f));
  EXPECT_TRUE(r2.quoted_field_too_long());
}

// ---------------------------------------------------------------- bounds

TEST(CsvBounds, OverlongLineIsDroppedAndCounted) {
  std::string text = kHeader;
  for (int i = 0; i < 20; ++i) text += Row(i, i == 3 ? std::string(kMaxLineBytes + 10, 'X') : "A");
  const auto raw = ReadTrajectoryCsvFromString(text, "long.csv");
  EXPECT_EQ(raw.size(), 19u);
  EXPECT_EQ(raw.dropped.CountOf("line too long"), 1);
  EXPECT_EQ(raw.line[3], 6);  // the rows after it keep their line numbers
}

TEST(CsvBounds, LineExactlyAtTheLimitIsKept) {
  const std::string cs(kMaxLineBytes - Row(3, "").size() + 1, 'X');  // the row without '\n' fills the limit
  std::string text = kHeader;
  for (int i = 0; i < 5; ++i) text += Row(i, i == 3 ? cs : "A");
  const auto raw = ReadTrajectoryCsvFromString(text, "limit.csv");
  EXPECT_EQ(raw.size(), 5u);
}

TEST(CsvBounds, OverlongHeaderIsRefusedAndNotEchoed) {
  const std::string text = std::string(kMaxLineBytes + 100, 'h') + "\n" + Rows(3);
  const std::string msg = MessageOf([&] { ReadTrajectoryCsvFromString(text, "hdr.csv"); });
  EXPECT_NE(msg.find("hdr.csv:1: header line longer than"), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 300u);
}

TEST(CsvBounds, TooManyColumnsIsRefusedQuickly) {
  std::string header;
  for (int i = 0; i < 100000; ++i) header += (i ? ",c" : "c") + std::to_string(i);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = MessageOf([&] { ReadTrajectoryCsvFromString(header + "\n1,2\n", "wide.csv"); });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(msg.find("header has 100000 columns (limit 1000)"), std::string::npos) << msg;
  EXPECT_LT(s, 2.0);
}

TEST(CsvBounds, ManyDistinctColumnsWithinTheLimitAreHandledLinearly) {
  std::string header;
  for (size_t i = 0; i + 1 < kMaxColumns; ++i) header += (i ? ",c" : "c") + std::to_string(i);
  header += ",c5";  // a duplicate in the last column, found by the linear check
  const std::string msg = MessageOf([&] { ReadTrajectoryCsvFromString(header + "\n", "dupwide.csv"); });
  EXPECT_NE(msg.find("duplicated column name 'c5' (columns 6 and " + std::to_string(kMaxColumns) + ")"),
            std::string::npos)
      << msg;
}

TEST(CsvBounds, StreamLongerThanTheLimitIsRefused) {
  CsvReadOptions o;
  o.max_file_bytes = 4096;
  const std::string text = kHeader + Rows(200);
  ASSERT_GT(text.size(), o.max_file_bytes);
  const std::string msg = MessageOf([&] { ReadTrajectoryCsvFromString(text, "big.csv", o); });
  EXPECT_NE(msg.find("file larger than the limit"), std::string::npos) << msg;
  // An endless line without a newline (as from /dev/zero) ends at the same limit.
  const std::string zeros(1 << 16, '\0');
  EXPECT_NE(MessageOf([&] { ReadTrajectoryCsvFromString(std::string(kHeader) + zeros, "zero.csv", o); })
                .find("file larger than the limit"),
            std::string::npos);
}

TEST_F(HostileInputTest, FileOverTheLimitIsRefusedBeforeReading) {
  CsvReadOptions o;
  o.max_file_bytes = 1000;
  const std::string p = Write("f.csv", kHeader + Rows(100));
  EXPECT_NE(MessageOf([&] { ReadTrajectoryCsv(p, o); }).find("file larger than the limit"), std::string::npos);
  o.max_file_bytes = 1 << 20;
  EXPECT_EQ(ReadTrajectoryCsv(p, o).size(), 100u);
}

TEST_F(HostileInputTest, NonRegularFilesAreRefused) {
  const fs::path fifo = dir_ / "pipe.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    ReadTrajectoryCsv(fifo.string());  // must not block
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNoInput);
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_NE(MessageOf([] { ReadTrajectoryCsv("/dev/zero"); }).find("not a regular file"), std::string::npos);
}

// ---------------------------------------------------------------- what messages echo

TEST(CsvEcho, FirstLineOfANonTableIsNotEchoed) {
  const std::string secret = "root:$6$s3cr3tHash:19000:0:99999:7:::";
  const std::string msg = MessageOf([&] { ReadTrajectoryCsvFromString(secret + "\nbin:*:19000\n", "shadow"); });
  EXPECT_NE(msg.find("shadow:1: missing required column"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("s3cr3t"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("root"), std::string::npos) << msg;
}

TEST(CsvEcho, ColumnNamesOfATableAreListed) {
  const std::string msg = MessageOf([] { ReadTrajectoryCsvFromString("timestamp,alt,speed (kt)\n1,2,3\n", "t.csv"); });
  EXPECT_NE(msg.find("columns found: timestamp, alt, speed (kt)"), std::string::npos) << msg;
  EXPECT_TRUE(LooksLikeColumnNames({"timestamp", "Unnamed 0", "ALT_STD_FT", "temp [K]", ""}));
  EXPECT_FALSE(LooksLikeColumnNames({"root:x:0:0:root:/root:/bin/bash"}));
  EXPECT_FALSE(LooksLikeColumnNames({std::string(65, 'a')}));
  EXPECT_FALSE(LooksLikeColumnNames({std::string("a\0b", 3)}));
}

TEST(CsvEcho, ListedColumnsAreCut) {
  std::string header = "timestamp";
  for (int i = 0; i < 500; ++i) header += ",column_" + std::to_string(i);
  const std::string msg = MessageOf([&] { ReadTrajectoryCsvFromString(header + "\n", "many.csv"); });
  EXPECT_NE(msg.find("columns found: timestamp, column_0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("..."), std::string::npos);
  EXPECT_LT(msg.size(), 600u);
}

// ---------------------------------------------------------------- types

TEST(CsvTypes, TypecodesCompareCaseInsensitively) {
  std::string text = kHeader;
  for (int i = 0; i < 10; ++i) text += Row(i, "A", i % 2 ? "a319" : "A319");
  EXPECT_EQ(ReadTrajectoryCsvFromString(text, "case.csv").size(), 10u);
  text += Row(10, "A", "B738");
  EXPECT_NE(MessageOf([&] { ReadTrajectoryCsvFromString(text, "case.csv"); }).find("mixed aircraft types"),
            std::string::npos);
}

// ---------------------------------------------------------------- manifests and directories

TEST_F(HostileInputTest, ManifestPathsOutsideItsFolderAreRefused) {
  Write("outside.csv", kHeader + Rows(3));
  Write("m/inside.csv", kHeader + Rows(3));
  const std::string abs = Write("m/abs.csv", "file\n" + (dir_ / "outside.csv").string() + "\n");
  const std::string up = Write("m/up.csv", "file\n../outside.csv\n");
  const std::string fine = Write("m/fine.csv", "file\ninside.csv\n./inside.csv\n");
  try {
    ReadManifest(abs);
    FAIL() << "absolute path accepted";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.column(), 1);
    EXPECT_EQ(e.kind(), ErrorKind::kData);
    EXPECT_NE(std::string(e.what()).find("absolute path"), std::string::npos) << e.what();
  }
  EXPECT_NE(MessageOf([&] { ReadManifest(up); }).find("leaves the manifest's folder"), std::string::npos);
  EXPECT_EQ(ReadManifest(fine).size(), 2u);
  EXPECT_EQ(ReadManifest(abs, true).size(), 1u);
  EXPECT_EQ(ReadManifest(up, true).size(), 1u);
  // Through a directory listing too.
  EXPECT_THROW(ListInputs({(dir_ / "m").string()}), DataError);
}

TEST_F(HostileInputTest, ManifestSymlinkLeavingItsFolderIsRefused) {
  Write("outside.csv", kHeader + Rows(3));
  fs::create_directories(dir_ / "m");
  fs::create_symlink(dir_ / "outside.csv", dir_ / "m" / "link.csv");
  const std::string m = Write("m/list.csv", "file\nlink.csv\n");
  EXPECT_NE(MessageOf([&] { ReadManifest(m); }).find("leaves the manifest's folder"), std::string::npos);
}

TEST_F(HostileInputTest, ManifestWithoutFileColumnDoesNotEchoANonTable) {
  const std::string m = Write("shadow", "root:$6$s3cr3t:19000::\n");
  const std::string msg = MessageOf([&] { ReadManifest(m); });
  EXPECT_NE(msg.find("manifest has no 'file' column"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("s3cr3t"), std::string::npos) << msg;
}

TEST_F(HostileInputTest, SymlinkLoopInADirectoryIsSkippedWithANote) {
  Write("in/a.csv", kHeader + Rows(3));
  fs::create_symlink("loop.csv", dir_ / "in" / "loop.csv");  // points at itself
  fs::create_symlink(dir_ / "in", dir_ / "in" / "sub");       // a directory loop, not followed
  std::vector<std::string> notes;
  const auto list = ListInputs({(dir_ / "in").string()}, &notes);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(fs::path(list[0].path).filename(), "a.csv");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("loop.csv: skipped"), std::string::npos) << notes[0];
  // Named directly, the loop is an unreadable input, not an internal error.
  try {
    ListInputs({(dir_ / "in" / "loop.csv").string()});
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kNoInput);
  }
}

}  // namespace
}  // namespace ste::io
