// Table-driven hostile-input suite for ste_fit: each case writes its fixture into a scratch
// directory, runs the real binary and checks the exit code, the stderr message (file:line:column
// where the input has one), and what is kept (summary.json, skipped, steps, dropped counts).
//
//   ste_cli_bad_inputs <case> <ste_fit> <scratch-dir> <data-dir>    run one case
//   ste_cli_bad_inputs --list                                       print the case names
//
// test/cli/CMakeLists.txt registers every case as ctest test cli.bad_input.<case>; the names
// are read from this file (lines starting with `  {"name",`), so the table is the only list.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <algorithm>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Row = std::vector<std::string>;

struct Env {
  fs::path ste_fit, dir, data;
  fs::path Out() const { return dir / "out"; }
  fs::path Summary() const { return Out() / "summary.json"; }
};

struct Run {
  int exit_code = -1;
  std::string out, err;
  long max_rss_kb = 0;
  double seconds = 0;
};

// ------------------------------------------------------------------ fixture helpers

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write fixture " + p.string());
}

Row Split(const std::string& line, char d = ',') {
  Row r;
  std::string f;
  std::istringstream s(line);
  while (std::getline(s, f, d)) r.push_back(f);
  if (!line.empty() && line.back() == d) r.push_back("");
  return r;
}

std::string Join(const Row& r, const std::string& d = ",") {
  std::string s;
  for (size_t i = 0; i < r.size(); ++i) s += (i ? d : "") + r[i];
  return s;
}

// The reference climb (A319, 1 s ADS-B, 298 rows, 900-12,875 ft). Columns:
// 0 timestamp, 1 icao24, 2 callsign, 3 typecode, 4 latitude, 5 longitude, 6 altitude,
// 7 groundspeed, 8 track, 9 vertical_rate, 10 onground, 11 squawk.
constexpr const char* kBase = "A319_3944e4_202110071409_climb.csv";
enum Col { kTs = 0, kIcao, kCallsign, kType, kLat, kLon, kAlt, kGs, kTrack, kVr, kOnGround, kSquawk };

struct Table {
  Row header;
  std::vector<Row> rows;
};

Table Base(const Env& e) {
  std::istringstream in(ReadText(e.data / "examples" / kBase));
  Table t;
  std::string line;
  std::getline(in, line);
  t.header = Split(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(Split(line));
  return t;
}

std::string ToCsv(const Table& t, const std::string& d = ",", const std::string& eol = "\n") {
  std::string s = Join(t.header, d) + eol;
  for (const auto& r : t.rows) s += Join(r, d) + eol;
  return s;
}

fs::path Write(const Env& e, const std::string& name, const std::string& text) {
  const fs::path p = e.dir / name;
  WriteText(p, text);
  return p;
}

// "2021-10-07 14:18:36+00:00" -> epoch seconds (the base file is all UTC, whole seconds).
long long Epoch(const std::string& iso) {
  std::tm tm{};
  std::istringstream s(iso.substr(0, 19));
  s >> std::get_time(&tm, "%Y-%m-%d %H:%M:%S");
  return static_cast<long long>(timegm(&tm));
}

std::string Iso(long long epoch, const char* fmt = "%Y-%m-%d %H:%M:%S+00:00") {
  const std::time_t t = static_cast<std::time_t>(epoch);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, fmt, &tm);
  return buf;
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// ------------------------------------------------------------------ the run

Run RunTool(const Env& e, const std::vector<std::string>& args) {
  const fs::path out_p = e.dir / "stdout.txt", err_p = e.dir / "stderr.txt";
  std::vector<std::string> argv_s = {e.ste_fit.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fo = open(out_p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = open(err_p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fo < 0 || fe < 0) _exit(127);
    dup2(fo, 1);
    dup2(fe, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  if (wait4(pid, &status, 0, &ru) < 0) throw std::runtime_error("wait4 failed");
  Run r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.max_rss_kb = ru.ru_maxrss;
  r.out = ReadText(out_p);
  r.err = ReadText(err_p);
  return r;
}

// ------------------------------------------------------------------ expectations

// Thrown by a setup that cannot run here (ctest reports the test as skipped: exit 77).
struct SkipCase : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Kept { kNoSummary, kSummary, kAny };

struct Case {
  const char* name;
  bool slow;
  // Writes the fixtures into env.dir and returns ste_fit's arguments. `--out <dir>/out` is
  // appended unless the arguments already contain --out.
  std::function<std::vector<std::string>(const Env&)> setup;
  int exit_code;
  const char* stderr_regex;  // ECMAScript, searched in stderr; nullptr: stderr must hold no "ste_fit:" error
  Kept kept;
  // Further checks on what is kept; returns "" when fine, else what is wrong.
  std::function<std::string(const Env&, const Run&, const json&)> check;
};

std::string Expect(bool ok, const std::string& what) { return ok ? "" : what; }

// Common checks on a summary.
std::function<std::string(const Env&, const Run&, const json&)> Fitted(int flights, int skipped = 0,
                                                                      int min_steps = 50) {
  return [=](const Env&, const Run&, const json& j) -> std::string {
    if (j["flights"].size() != static_cast<size_t>(flights))
      return "flights: " + std::to_string(j["flights"].size()) + " instead of " + std::to_string(flights);
    if (j["skipped"].size() != static_cast<size_t>(skipped))
      return "skipped: " + std::to_string(j["skipped"].size()) + " instead of " + std::to_string(skipped);
    if (j["steps_used"].get<int>() < min_steps)
      return "steps_used " + std::to_string(j["steps_used"].get<int>()) + " < " + std::to_string(min_steps);
    return "";
  };
}

// Fitted + one flight's dropped[reason] == n (n < 0: at least one).
std::function<std::string(const Env&, const Run&, const json&)> Dropped(const std::string& reason, int n) {
  return [=](const Env& e, const Run& r, const json& j) -> std::string {
    std::string s = Fitted(1)(e, r, j);
    if (!s.empty()) return s;
    const json& d = j["flights"][0]["dropped"];
    if (!d.contains(reason)) return "flights[0].dropped has no '" + reason + "': " + d.dump();
    const int got = d[reason].get<int>();
    return Expect(n < 0 ? got > 0 : got == n, "dropped['" + reason + "'] = " + std::to_string(got) +
                                                  ", expected " + (n < 0 ? "> 0" : std::to_string(n)));
  };
}

// Fitted + a flight warning matching the regex, also printed on stdout.
std::function<std::string(const Env&, const Run&, const json&)> Warned(const std::string& re) {
  return [=](const Env& e, const Run& r, const json& j) -> std::string {
    std::string s = Fitted(1, 0, 20)(e, r, j);
    if (!s.empty()) return s;
    for (const auto& w : j["flights"][0]["warnings"])
      if (std::regex_search(w.get<std::string>(), std::regex(re)))
        return Expect(std::regex_search(r.err, std::regex("ste_fit: warning: .*" + re)),
                      "warning not printed on stderr: " + re);
    return "no flight warning matches '" + re + "': " + j["flights"][0]["warnings"].dump();
  };
}

// The base climb and a second aircraft's (3,000 ft higher, 0.5 deg north, 0.5 s later, its
// own icao24), rows interleaved in time; with_icao24 false drops that column.
Table Interleaved(const Table& base, bool with_icao24) {
  Table t;
  t.header = base.header;
  for (const Row& r : base.rows) {
    t.rows.push_back(r);
    Row o = r;
    o[kTs] = Iso(Epoch(r[kTs]), "%Y-%m-%d %H:%M:%S.500+00:00");
    o[kIcao] = "abc123";
    o[kAlt] = Num(std::stod(r[kAlt]) + 3000.0);
    o[kLat] = Num(std::stod(r[kLat]) + 0.5);
    t.rows.push_back(o);
  }
  if (!with_icao24) {
    t.header.erase(t.header.begin() + kIcao);
    for (auto& r : t.rows) r.erase(r.begin() + kIcao);
  }
  return t;
}

std::vector<std::string> Args(const fs::path& p, std::vector<std::string> more = {"--type", "A319"}) {
  more.insert(more.begin(), p.string());
  return more;
}

// A setup that writes the base table after `edit` and returns [file].
std::function<std::vector<std::string>(const Env&)> Edited(const char* file, std::function<void(Table&)> edit,
                                                          std::vector<std::string> more = {}) {
  return [=](const Env& e) {
    Table t = Base(e);
    edit(t);
    return Args(Write(e, file, ToCsv(t)), more);
  };
}

const std::vector<Case>& Cases() {
  // clang-format off
  static const std::vector<Case> kCases = {
  // ---- file-level garbage: nothing is kept, the message names the file (and line 1 where a header exists)
  {"empty_file", false, [](const Env& e) { return Args(Write(e, "empty.csv", "")); },
   65, R"(empty\.csv: empty file \(no header line\))", Kept::kNoSummary, nullptr},
  {"blank_lines_only", false, [](const Env& e) { return Args(Write(e, "blank.csv", "\n\n\r\n")); },
   65, R"(blank\.csv:1: empty file or blank header line)", Kept::kNoSummary, nullptr},
  {"header_only", false, [](const Env& e) { return Args(Write(e, "header.csv", ToCsv(Table{Base(e).header, {}}))); },
   65, R"(header\.csv:1: header only: no data rows)", Kept::kNoSummary, nullptr},
  {"binary_garbage", false, [](const Env& e) {
     std::string s;
     for (int i = 0; i < 4096; ++i) s += static_cast<char>((i * 7919 + 13) % 256);
     return Args(Write(e, "garbage.csv", s)); },
   65, R"(garbage\.csv:1: binary data)", Kept::kNoSummary, nullptr},
  {"latin1_header", false, [](const Env& e) {
     Table t = Base(e); t.header[kCallsign] = "indicatif\xE9";
     return Args(Write(e, "latin1.csv", ToCsv(t))); },
   65, R"(latin1\.csv:1: binary data: .*invalid UTF-8)", Kept::kNoSummary, nullptr},
  {"gzip_file", false, [](const Env& e) { return Args(Write(e, "flight.csv", std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03", 10) + "abc")); },
   65, R"(flight\.csv:1: binary data: .*gzip-compressed data: name the file \.csv\.gz)", Kept::kNoSummary, nullptr},
  {"gzip_damaged", false, [](const Env& e) { return Args(Write(e, "flight.csv.gz", std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03", 10) + "abc")); },
   66, R"(flight\.csv\.gz: damaged or truncated gzip data \(zlib: )", Kept::kNoSummary, nullptr},
  {"nul_in_data_rows", false, Edited("nul.csv", [](Table& t) { for (size_t i = 10; i < 20; ++i) t.rows[i][kCallsign] = std::string("A\0B", 3); }),
   0, nullptr, Kept::kSummary, Dropped("binary data", 10)},

  // ---- encodings and dialects that must just work
  {"utf8_bom", false, [](const Env& e) { return Args(Write(e, "bom.csv", "\xEF\xBB\xBF" + ToCsv(Base(e)))); },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"crlf", false, [](const Env& e) { return Args(Write(e, "crlf.csv", ToCsv(Base(e), ",", "\r\n"))); },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"bom_crlf_no_final_newline", false, [](const Env& e) {
     std::string s = "\xEF\xBB\xBF" + ToCsv(Base(e), ",", "\r\n"); s.resize(s.size() - 2);
     return Args(Write(e, "bomcrlf.csv", s)); },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"quoted_fields_with_commas", false, Edited("quoted.csv", [](Table& t) {
     t.header[kCallsign] = "\"callsign\"";
     for (auto& r : t.rows) r[kCallsign] = "\"AFR, 64 \"\"JN\"\"\""; }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j);
     return s.empty() ? Expect(j["flights"][0]["callsign"] == "AFR, 64 \"JN\"", "callsign " + j["flights"][0]["callsign"].dump()) : s; }},
  {"semicolon_decimal_comma", false, [](const Env& e) {
     Table t = Base(e);
     for (auto& r : t.rows) for (auto& f : r) std::replace(f.begin(), f.end(), '.', ',');
     return Args(Write(e, "semi.csv", ToCsv(t, ";"))); },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"tab_separated", false, [](const Env& e) { return Args(Write(e, "tab.csv", ToCsv(Base(e), "\t"))); },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"columns_reordered_and_uppercase", false, [](const Env& e) {
     Table t = Base(e);
     for (auto& h : t.header) for (auto& c : h) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
     std::swap(t.header[kTs], t.header[kAlt]);
     for (auto& r : t.rows) std::swap(r[kTs], r[kAlt]);
     return Args(Write(e, "upper.csv", ToCsv(t))); },
   0, nullptr, Kept::kSummary, Fitted(1)},

  // ---- header problems: line 1, the column where one is to blame
  {"missing_altitude_column", false, Edited("noalt.csv", [](Table& t) { t.header[kAlt] = "alt"; }),
   65, R"(noalt\.csv:1: missing required column altitude; columns found: timestamp, .*alt,)", Kept::kNoSummary, nullptr},
  {"missing_speed_column", false, Edited("nospeed.csv", [](Table& t) { t.header[kGs] = "speed"; }),
   65, R"(nospeed\.csv:1: missing required column a speed \(groundspeed, TAS or CAS\))", Kept::kNoSummary, nullptr},
  {"duplicated_column", false, Edited("dup.csv", [](Table& t) { t.header[kTrack] = "altitude"; }),
   65, R"(dup\.csv:1:9: duplicated column name 'altitude' \(columns 7 and 9\))", Kept::kNoSummary, nullptr},
  {"column_map_to_absent_header", false, Edited("map.csv", [](Table&) {}, {"--column", "altitude=ALT_STD_FT"}),
   65, R"(map\.csv:1: column 'ALT_STD_FT' \(given for altitude\) not found; columns found:)", Kept::kNoSummary, nullptr},
  {"column_map_renamed_header", false, Edited("renamed.csv", [](Table& t) { t.header[kAlt] = "ALT_STD_FT"; },
     {"--column", "altitude=ALT_STD_FT"}),
   0, nullptr, Kept::kSummary, Fitted(1)},

  // ---- cell problems: rows dropped and counted; fatal only when nothing is left
  {"non_numeric_altitude_some_rows", false, Edited("nonnum.csv", [](Table& t) { t.rows[40][kAlt] = "12.5oo"; t.rows[41][kAlt] = "abc"; }),
   0, nullptr, Kept::kSummary, Dropped("non-numeric altitude", 2)},
  {"non_numeric_altitude_all_rows", false, Edited("allbad.csv", [](Table& t) { for (auto& r : t.rows) r[kAlt] = "high"; }),
   65, R"(allbad\.csv:2:7: no usable row; first problem: non-numeric altitude 'high' in column 7 \(altitude\))", Kept::kNoSummary, nullptr},
  {"nan_inf_cells", false, Edited("naninf.csv", [](Table& t) {
     t.rows[30][kAlt] = "NaN"; t.rows[31][kAlt] = "inf"; t.rows[32][kGs] = "-Infinity"; t.rows[33][kTrack] = "nan";
     t.rows[34][kAlt] = "1e999"; }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Dropped("missing altitude", 3)(e, r, j);
     return s.empty() ? Dropped("missing speed", 1)(e, r, j) : s; }},
  {"all_altitudes_nan", false, Edited("allnan.csv", [](Table& t) { for (auto& r : t.rows) r[kAlt] = "NaN"; }),
   65, R"(allnan\.csv: no usable climb segment: no row has time, altitude and speed in range)", Kept::kNoSummary, nullptr},
  {"empty_cells", false, Edited("emptycells.csv", [](Table& t) {
     for (size_t i = 50; i < 60; ++i) t.rows[i][kGs] = "";
     for (size_t i = 60; i < 65; ++i) t.rows[i][kVr] = "";
     t.rows[70][kTs] = ""; }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Dropped("missing speed", 10)(e, r, j);
     return s.empty() ? Dropped("missing timestamp", 1)(e, r, j) : s; }},
  {"wrong_field_count_rows", false, Edited("fields.csv", [](Table& t) { t.rows[5].push_back("extra"); t.rows[6].pop_back(); }),
   0, nullptr, Kept::kSummary, Dropped("wrong number of fields", 2)},
  {"unterminated_quote_last_row", false, [](const Env& e) { return Args(Write(e, "quote.csv", ToCsv(Base(e)) + "2021-10-07 14:23:34+00:00,3944e4,\"AFR64JN,A319\n")); },
   0, nullptr, Kept::kSummary, Dropped("unterminated quote", 1)},
  {"huge_line", false, Edited("huge.csv", [](Table& t) { t.rows[3][kCallsign] = std::string(4 << 20, 'X'); }),
   0, nullptr, Kept::kSummary, Dropped("line too long", 1)},
  {"stray_quote_in_unquoted_field", false, Edited("stray.csv", [](Table& t) { t.rows[10][kCallsign] = "AFR\"64JN"; }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {  // was: 100 rows swallowed, exit 0
     std::string s = Fitted(1)(e, r, j);
     if (!s.empty()) return s;
     // Rows, not grid points: the clean-configuration check's grid points are preprocessing's.
     bool rows_dropped = false;
     for (const auto& [reason, n] : j["flights"][0]["dropped"].items())
       rows_dropped = rows_dropped || reason.rfind("grid points", 0) != 0;
     return Expect(j["flights"][0]["rows_read"] == Base(e).rows.size() && !rows_dropped,
                   "rows lost: rows_read " + j["flights"][0]["rows_read"].dump() + ", dropped " + j["flights"][0]["dropped"].dump()); }},
  {"open_quote_closed_rows_later", false, Edited("openq.csv", [](Table& t) {
     t.rows[10][kCallsign] = "\"AFR64JN"; t.rows[60][kCallsign] = "X\""; t.rows[100][kTs] = "garbage"; }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Dropped("unterminated quote", 1)(e, r, j);
     if (!s.empty()) return s;
     // Line numbers are physical lines: row 100 is on line 102.
     return Expect(j["flights"][0]["rows_read"] == Base(e).rows.size() - 2 &&
                   std::regex_search(j["flights"][0]["warnings"].dump(), std::regex("invalid timestamp")),
                   "rows_read " + j["flights"][0]["rows_read"].dump()); }},

  // ---- timestamps
  {"timestamps_iso_T_Z_fraction", false, Edited("isoz.csv", [](Table& t) {
     for (auto& r : t.rows) r[kTs] = Iso(Epoch(r[kTs]), "%Y-%m-%dT%H:%M:%S.000Z"); }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j);
     return s.empty() ? Expect(j["flights"][0]["start_epoch_s"].get<double>() > 1633616000, "start_epoch_s") : s; }},
  {"timestamps_with_offsets", false, Edited("tz.csv", [](Table& t) {
     // The same instants written as Paris local time (+02:00), then New York (-0400).
     for (size_t i = 0; i < t.rows.size(); ++i)
       t.rows[i][kTs] = i % 2 ? Iso(Epoch(t.rows[i][kTs]) + 7200, "%Y-%m-%d %H:%M:%S+02:00")
                              : Iso(Epoch(t.rows[i][kTs]) - 14400, "%Y-%m-%dT%H:%M:%S-0400"); }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j);
     if (!s.empty()) return s;
     const json& d = j["flights"][0]["dropped"];
     return Expect(!d.contains("duplicate timestamp") && !d.contains("invalid timestamp"), "offsets misread: " + d.dump()); }},
  {"timestamps_epoch_seconds", false, Edited("epoch.csv", [](Table& t) { for (auto& r : t.rows) r[kTs] = std::to_string(Epoch(r[kTs])) + ".0"; }),
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"timestamps_epoch_ms", false, Edited("epochms.csv", [](Table& t) { for (auto& r : t.rows) r[kTs] = std::to_string(Epoch(r[kTs]) * 1000); },
     {"--unit", "timestamp=ms"}),
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"timestamps_epoch_ms_without_unit", false, Edited("ms.csv", [](Table& t) { for (auto& r : t.rows) r[kTs] = std::to_string(Epoch(r[kTs]) * 1000); }),
   65, R"(ms\.csv: no usable climb segment: 1 grid points \(minimum 10\) after cutting at gaps > 30 s; median sampling interval 1000 s: milliseconds\? \(--unit timestamp=ms\))", Kept::kNoSummary, nullptr},
  {"timestamps_unparseable", false, Edited("usdate.csv", [](Table& t) { for (auto& r : t.rows) r[kTs] = Iso(Epoch(r[kTs]), "%m/%d/%Y %H:%M:%S"); }),
   65, R"(usdate\.csv:2:1: no usable row; first problem: invalid timestamp '10/07/2021 14:18:36' in column 1 \(timestamp\))", Kept::kNoSummary, nullptr},
  {"timestamps_going_backwards", false, Edited("back.csv", [](Table& t) { std::swap(t.rows[100][kTs], t.rows[101][kTs]); }),
   65, R"(back\.csv:103:1: timestamp goes backwards: '2021-10-07 14:20:16\+00:00' is 1 s before the row on line 102)", Kept::kNoSummary, nullptr},
  {"duplicate_timestamps", false, Edited("duptime.csv", [](Table& t) { for (size_t i = 100; i < 110; ++i) t.rows[i + 1][kTs] = t.rows[i][kTs], ++i; }),
   0, nullptr, Kept::kSummary, Dropped("duplicate timestamp", 5)},
  {"timestamp_jump_decades", false, Edited("jump.csv", [](Table& t) {  // was: 15 GB and 71 s, exit 0
     for (size_t i = 150; i < t.rows.size(); ++i) t.rows[i][kTs] = std::to_string(Epoch(t.rows[i][kTs]) + 1000000000LL); }),
   65, R"(jump\.csv:\d+: climb segment spans 1000000\d\d\d s \(1000000\d\d\d grid points of 1 s, limit 10000000\): timestamps jump)",
   Kept::kNoSummary, [](const Env&, const Run& r, const json&) {
     return Expect(r.max_rss_kb < 200 * 1024, "peak RSS " + std::to_string(r.max_rss_kb) + " kB"); }},
  {"gap_10h_mid_climb", false, Edited("gap.csv", [](Table& t) {
     for (size_t i = 150; i < t.rows.size(); ++i) t.rows[i][kTs] = Iso(Epoch(t.rows[i][kTs]) + 36000); }),
   0, nullptr, Kept::kSummary, Warned("segment cut at gaps longer than 30 s")},

  // ---- physically odd data
  {"metres_labelled_feet", false, Edited("metres.csv", [](Table& t) {
     for (auto& r : t.rows) r[kAlt] = Num(std::stod(r[kAlt]) * 0.3048); }),
   65, R"(metres\.csv: no climb through 3000-10000 ft: altitude range 274-3924 ft.*metres)", Kept::kNoSummary, nullptr},
  {"metres_labelled_feet_low_window", false, Edited("metres2.csv", [](Table& t) {
     for (auto& r : t.rows) r[kAlt] = Num(std::stod(r[kAlt]) * 0.3048); }, {"--climb-floor", "1000", "--climb-ceiling", "3500"}),
   0, nullptr, Kept::kSummary, Warned("altitudes look like metres labelled as feet")},
  {"negative_speeds_some_rows", false, Edited("negspeed.csv", [](Table& t) { for (size_t i = 80; i < 90; ++i) t.rows[i][kGs] = "-" + t.rows[i][kGs]; }),
   0, nullptr, Kept::kSummary, Dropped("speed out of range (50 kt, 700 kt)", 10)},
  {"absurd_speeds_all_rows", false, Edited("fast.csv", [](Table& t) { for (auto& r : t.rows) r[kGs] = Num(std::stod(r[kGs]) * 10); }),
   65, R"(fast\.csv: no usable climb segment: no row has time, altitude and speed in range)", Kept::kNoSummary, nullptr},
  {"speeds_implausibly_low", false, Edited("slow.csv", [](Table& t) { for (auto& r : t.rows) r[kGs] = Num(std::stod(r[kGs]) * 0.3); }),
   65, R"(slow\.csv: no climb through 3000-10000 ft: .*dropped: \d+ speed out of range \(50 kt, 700 kt\))", Kept::kNoSummary, nullptr},
  {"speeds_implausibly_high", false, Edited("quick.csv", [](Table& t) { for (auto& r : t.rows) r[kGs] = Num(std::stod(r[kGs]) * 2.0); }),
   0, nullptr, Kept::kSummary, Warned("airspeeds look absurd for a climb through 3000-10000 ft \\(median \\d+ kt\\): check the speed unit")},
  {"ground_only", false, Edited("ground.csv", [](Table& t) {
     for (auto& r : t.rows) { r[kAlt] = "0.0"; r[kGs] = "15.0"; r[kVr] = "0.0"; } }),
   65, R"(ground\.csv: no usable climb segment: no row has time, altitude and speed in range; dropped: 298 speed out of range \(50 kt, 700 kt\))", Kept::kNoSummary, nullptr},
  // Impossible states (were fitted and called converged, exit 0): dropped by reason at the data boundary.
  {"vertical_rate_1e9", false, Edited("vr.csv", [](Table& t) { for (auto& r : t.rows) r[kVr] = "1e9"; }),
   65, R"(vr\.csv: no usable climb segment: no row .*dropped: 298 vertical rate out of range \(\+-15000 ft/min\))", Kept::kNoSummary, nullptr},
  {"vertical_rate_1e9_some_rows", false, Edited("vrsome.csv", [](Table& t) { for (size_t i = 100; i < 105; ++i) t.rows[i][kVr] = "1e9"; }),
   0, nullptr, Kept::kSummary, Dropped("vertical rate out of range (+-15000 ft/min)", 5)},
  {"temperature_zero_kelvin", false, Edited("zeroK.csv", [](Table& t) {
     t.header.push_back("temperature"); for (auto& r : t.rows) r.push_back("0"); }),
   65, R"(zeroK\.csv: no usable climb segment: .*dropped: 298 temperature out of range \[173 K, 340 K\])", Kept::kNoSummary, nullptr},
  {"temperature_million_kelvin", false, Edited("hotK.csv", [](Table& t) {
     t.header.push_back("temperature"); for (auto& r : t.rows) r.push_back("1e6"); }),
   65, R"(hotK\.csv: no usable climb segment: .*temperature out of range)", Kept::kNoSummary, nullptr},
  {"temperature_some_rows_absurd", false, Edited("someK.csv", [](Table& t) {
     t.header.push_back("temperature");
     for (size_t i = 0; i < t.rows.size(); ++i) t.rows[i].push_back(i >= 120 && i < 130 ? "0" : "270"); }),
   0, nullptr, Kept::kSummary, Dropped("temperature out of range [173 K, 340 K]", 10)},
  {"speeds_12_kt", false, Edited("kt12.csv", [](Table& t) { for (auto& r : t.rows) r[kGs] = "12"; }),
   65, R"(kt12\.csv: no usable climb segment: .*dropped: 298 speed out of range \(50 kt, 700 kt\))", Kept::kNoSummary, nullptr},
  {"speeds_60_kt", false, Edited("kt60.csv", [](Table& t) { for (auto& r : t.rows) r[kGs] = "60"; }),
   65, R"(kt60\.csv: no usable climb segment: 0 usable grid points .*lift coefficient above 3 at OEW.*too low for the aircraft's weight)",
   Kept::kNoSummary, nullptr},
  {"climb_window_above_ceiling", false, Edited("high.csv", [](Table& t) {
     for (auto& r : t.rows) r[kAlt] = Num(std::stod(r[kAlt]) * 5); }, {"--type", "A319", "--climb-floor", "45000", "--climb-ceiling", "64000"}),
   78, R"(preprocessing options: .*climb window must lie within \[-1500, 51000\] ft)", Kept::kNoSummary, nullptr},

  {"descent_only", false, Edited("descent.csv", [](Table& t) {
     const size_t n = t.rows.size();
     for (size_t i = 0; i < n / 2; ++i) for (int c : {kAlt, kGs, kLat, kLon}) std::swap(t.rows[i][c], t.rows[n - 1 - i][c]);
     for (auto& r : t.rows) r[kVr] = "-" + r[kVr]; }),
   65, R"(descent\.csv: no climb through 3000-10000 ft: altitude range 900-12875 ft \(the window is crossed, but not climbing\))", Kept::kNoSummary, nullptr},
  {"rows_100_sparse", false, Edited("r100.csv", [](Table& t) {
     std::vector<Row> keep; for (size_t i = 0; i < t.rows.size(); i += 3) keep.push_back(t.rows[i]); keep.resize(100); t.rows = keep; }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1, 0, 20)(e, r, j);
     return s.empty() ? Expect(j["flights"][0]["rows_read"] == 100, "rows_read " + j["flights"][0]["rows_read"].dump()) : s; }},
  {"rows_100_too_short", false, Edited("short.csv", [](Table& t) { t.rows.resize(100); }),
   65, R"(short\.csv: no climb through 3000-10000 ft: altitude range 900-3\d\d\d ft)", Kept::kNoSummary, nullptr},

  // ---- aircraft types
  {"mixed_types_in_one_file", false, Edited("mixed.csv", [](Table& t) { for (size_t i = 120; i < t.rows.size(); ++i) t.rows[i][kType] = "B738"; }, {}),
   65, R"(mixed\.csv:122:4: mixed aircraft types: typecode 'B738' here, 'A319' since line 2)", Kept::kNoSummary, nullptr},
  {"unknown_type_option", false, Edited("zzzz.csv", [](Table&) {}, {"--type", "ZZZZ"}),
   78, R"(unknown aircraft type 'ZZZZ'; known types: .*A319.*B738)", Kept::kNoSummary, nullptr},
  {"unknown_type_column", false, Edited("zzzzcol.csv", [](Table& t) { for (auto& r : t.rows) r[kType] = "ZZZZ"; }, {}),
   78, R"(type ZZZZ: unknown aircraft type 'ZZZZ'; known types: .*A319.*B738)", Kept::kNoSummary, nullptr},
  {"no_typecode_no_type", false, Edited("notype.csv", [](Table& t) { t.header[kType] = "model"; }, {}),
   64, R"(notype\.csv: no typecode column and no --type given)", Kept::kNoSummary, nullptr},
  {"lowercase_type_option", false, Edited("lower.csv", [](Table& t) { t.header[kType] = "model"; }, {"--type", "a319"}),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j); return s.empty() ? Expect(j["type"] == "A319", "type " + j["type"].dump()) : s; }},

  // ---- input lists
  {"nonexistent_input", false, [](const Env& e) { return Args(e.dir / "nope.csv"); },
   66, R"(nope\.csv: no such file or directory)", Kept::kNoSummary, nullptr},
  {"empty_directory", false, [](const Env& e) { fs::create_directories(e.dir / "in"); return Args(e.dir / "in"); },
   66, R"(no trajectory files found in .*/in)", Kept::kNoSummary, nullptr},
  {"manifest_missing_file", false, [](const Env& e) {
     Write(e, "good.csv", ToCsv(Base(e)));
     return std::vector<std::string>{"--manifest", Write(e, "manifest.csv", "file,typecode\ngood.csv,A319\nmissing.csv,A319\n").string()}; },
   66, R"(manifest\.csv:3:1: listed file '.*missing\.csv' does not exist)", Kept::kNoSummary, nullptr},
  {"manifest_empty_file_cell", false, [](const Env& e) {
     return std::vector<std::string>{"--manifest", Write(e, "manifest.csv", "typecode,file\nA319,\n").string()}; },
   65, R"(manifest\.csv:2:2: empty 'file' cell)", Kept::kNoSummary, nullptr},
  {"manifest_without_file_column", false, [](const Env& e) {
     return std::vector<std::string>{"--manifest", Write(e, "manifest.csv", "path,typecode\ngood.csv,A319\n").string()}; },
   65, R"(manifest\.csv:1: manifest has no 'file' column; columns found: path, typecode)", Kept::kNoSummary, nullptr},
  {"manifest_typecode_for_file", false, [](const Env& e) {
     Table t = Base(e); t.header[kType] = "model";
     Write(e, "sub/flight.csv", ToCsv(t));
     return std::vector<std::string>{"--manifest", Write(e, "manifest.csv", "file;typecode\nsub/flight.csv;A319\n").string()}; },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"directory_one_good_one_bad", false, [](const Env& e) {
     Write(e, "in/a_good.csv", ToCsv(Base(e)));
     Table bad = Base(e); bad.rows.resize(50);
     Write(e, "in/b_bad.csv", ToCsv(bad));
     Write(e, "in/lookup.csv", "code,name\nA319,Airbus\n");
     return Args(e.dir / "in", {}); },
   0, R"(skipped .*b_bad\.csv: no climb through 3000-10000 ft)", Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1, 1)(e, r, j);
     if (!s.empty()) return s;
     return Expect(j["skipped"][0]["file"].get<std::string>().find("b_bad.csv") != std::string::npos &&
                   j["skipped"][0]["error_kind"] == "data", "skipped entry " + j["skipped"].dump()); }},
  {"all_inputs_bad", false, [](const Env& e) {
     Write(e, "in/a.csv", ""); Write(e, "in/b.csv", ToCsv(Table{Base(e).header, {}}));
     return std::vector<std::string>{(e.dir / "in" / "a.csv").string(), (e.dir / "in" / "b.csv").string(), "--type", "A319"}; },
   65, R"(skipped .*a\.csv: empty file[^]*skipped .*b\.csv:1: header only[^]*no usable flight in the input)", Kept::kNoSummary, nullptr},

  // ---- output
  {"out_unwritable", false, [](const Env& e) {
     WriteText(e.dir / "blocker", "a file where a directory is wanted");
     return Args(Write(e, "flight.csv", ToCsv(Base(e))), {"--type", "A319", "--out", (e.dir / "blocker" / "out").string()}); },
   73, R"(blocker/out: cannot create output directory)", Kept::kNoSummary, [](const Env& e, const Run&, const json&) {
     return Expect(fs::is_regular_file(e.dir / "blocker") && ReadText(e.dir / "blocker").rfind("a file", 0) == 0, "blocker changed"); }},
  {"out_empty_path", false, [](const Env& e) {
     return Args(Write(e, "flight.csv", ToCsv(Base(e))), {"--type", "A319", "--out", ""}); },
   64, R"(--out: an empty path)", Kept::kNoSummary, nullptr},
  {"out_is_a_file", false, [](const Env& e) {
     WriteText(e.dir / "notadir", "a file");
     return Args(Write(e, "flight.csv", ToCsv(Base(e))), {"--type", "A319", "--out", (e.dir / "notadir").string()}); },
   73, R"(notadir: the output path exists and is not a directory)", Kept::kNoSummary, [](const Env& e, const Run&, const json&) {
     return Expect(ReadText(e.dir / "notadir") == "a file", "the file was changed"); }},
  {"out_dangling_symlink", false, [](const Env& e) {
     fs::create_symlink(e.dir / "nowhere", e.dir / "dangling");
     return Args(Write(e, "flight.csv", ToCsv(Base(e))), {"--type", "A319", "--out", (e.dir / "dangling").string()}); },
   73, R"(dangling: cannot create output directory)", Kept::kNoSummary, nullptr},
  {"out_readonly_directory", false, [](const Env& e) {
     if (::geteuid() == 0) throw SkipCase("running as root: permissions do not stop writes");
     fs::create_directories(e.Out());
     fs::permissions(e.Out(), fs::perms::owner_read | fs::perms::owner_exec);
     return Args(Write(e, "flight.csv", ToCsv(Base(e)))); },
   73, R"(cannot (create|write) output)", Kept::kNoSummary, [](const Env& e, const Run&, const json&) {
     fs::permissions(e.Out(), fs::perms::owner_all);
     return Expect(fs::is_empty(e.Out()), "partial files left in the read-only --out"); }},
  // A summary.json no run recorded is a foreign file: refused without --force (test/cli/output_dir_test.sh);
  // with it, replaced atomically.
  {"out_summary_exists", false, [](const Env& e) {
     WriteText(e.Summary(), "{\"old\": true}");
     return Args(Write(e, "flight.csv", ToCsv(Base(e))), {"--type", "A319", "--force"}); },
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j);
     if (!s.empty()) return s;
     if (j.contains("old")) return std::string("summary.json not replaced");
     for (const auto& f : fs::directory_iterator(e.Out()))
       if (f.path().filename().string().find(".tmp.") != std::string::npos) return "temporary left: " + f.path().string();
     return std::string(); }},

  // ---- options
  {"no_inputs", false, [](const Env&) { return std::vector<std::string>{"--type", "A319"}; },
   64, R"(ste_fit: no input files)", Kept::kNoSummary, nullptr},
  {"unknown_option", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--frobnicate"}); },
   64, R"(--frobnicate)", Kept::kNoSummary, nullptr},
  {"sigma_cd_negative", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--sigma-cd", "-1"}); },
   64, R"(--sigma-cd)", Kept::kNoSummary, nullptr},
  {"max_iterations_not_a_number", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--max-iterations", "many"}); },
   64, R"(--max-iterations)", Kept::kNoSummary, nullptr},
  {"model_unknown", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--model", "magic"}); },
   64, R"(--model)", Kept::kNoSummary, nullptr},
  {"unit_unknown", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--unit", "altitude=furlong"}); },
   64, R"(--unit altitude=furlong: unit override: unit 'furlong' not accepted for column 'altitude')", Kept::kNoSummary, nullptr},
  {"column_spec_malformed", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--column", "altitude"}); },
   64, R"(--column: expected name=value, got 'altitude')", Kept::kNoSummary, nullptr},
  {"climb_window_inverted", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--climb-floor", "10000", "--climb-ceiling", "3000"}); },
   78, R"(ste_fit: --climb-floor 10000: must be below --climb-ceiling 3000)", Kept::kNoSummary, nullptr},
  {"climb_window_nan", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--climb-floor", "nan"}); },
   78, R"(ste_fit: --climb-floor nan: must be a finite altitude)", Kept::kNoSummary, nullptr},
  {"grid_step_negative", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--grid-step", "-1"}); },
   78, R"(ste_fit: --grid-step -1: must be >= 0 s)", Kept::kNoSummary, nullptr},
  {"e_range_inverted", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--e-min", "0.99", "--e-max", "0.5"}); },
   78, R"(ste_fit: --e-min 0.99: must be below --e-max 0.5)", Kept::kNoSummary, nullptr},
  {"e_bounds_exclude_prior_mean", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--e-min", "0.85"}); },
   78, R"(ste_fit: --e-min 0.85: must, with --e-max 1, enclose the mean 0.8 of the prior of e)", Kept::kNoSummary, nullptr},
  {"e_prior_malformed", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--e-prior", "0.8"}); },
   64, R"(ste_fit: --e-prior 0.8: expected paper, uniform or MEAN,SD)", Kept::kNoSummary, nullptr},
  {"e_prior_mean_outside_bounds", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--e-prior", "1.2,0.05"}); },
   64, R"(ste_fit: --e-prior 1.2,0.05: expected .* MEAN within \[0.6, 1\])", Kept::kNoSummary, nullptr},
  {"max_clean_cl_too_low", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--max-clean-cl", "0.3"}); },
   78, R"(ste_fit: --max-clean-cl 0.3: must be 0 \(keep every grid point\) or a lift coefficient within \[0.5, 3\])", Kept::kNoSummary, nullptr},
  {"engine_unknown", false, Edited("eng.csv", [](Table&) {}, {"--type", "A319", "--engine", "WARP-9"}),
   78, R"(unknown engine 'WARP-9'; known engines:)", Kept::kNoSummary, nullptr},
  {"seed_negative", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--seed", "-1"}); },
   64, R"(--seed: seed '-1' must be a whole number)", Kept::kNoSummary, nullptr},
  {"seed_too_large", false, [](const Env& e) { return Args(Write(e, "f.csv", "x"), {"--seed", "99999999999999999999"}); },
   64, R"(--seed: seed '99999999999999999999' must be a whole number)", Kept::kNoSummary, nullptr},
  {"column_option_before_input", false, [](const Env& e) {  // was: the file taken as a second --column value
     Table t = Base(e); t.header[kAlt] = "ALT_STD_FT";
     const fs::path p = Write(e, "renamed.csv", ToCsv(t));
     return std::vector<std::string>{"--column", "altitude=ALT_STD_FT", "--unit", "altitude=ft", p.string(), "--type", "A319"}; },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"type_option_disagrees_with_file", false, Edited("disagree.csv", [](Table&) {}, {"--type", "A320"}),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Warned("--type A320 overrides the file's typecode A319: fitted as A320")(e, r, j);
     return s.empty() ? Expect(j["type"] == "A320", "type " + j["type"].dump()) : s; }},
  {"typecode_case_mixed", false, Edited("case.csv", [](Table& t) { for (size_t i = 0; i < t.rows.size(); i += 2) t.rows[i][kType] = "a319"; }, {}),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j);
     return s.empty() ? Expect(j["type"] == "A319", "type " + j["type"].dump()) : s; }},

  // ---- text that is not valid UTF-8 (was: exit 70, json type_error 316, every output lost)
  {"invalid_utf8_callsign", false, Edited("utf8.csv", [](Table& t) {
     for (auto& r : t.rows) { r[kCallsign] = "AFR\xFF" "64"; r[kIcao] = "39\xC0" "4e4"; } }),
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j);
     if (!s.empty()) return s;
     return Expect(j["flights"][0]["callsign"] == "AFR\xEF\xBF\xBD" "64" && j["flights"][0]["icao24"] == "39\xEF\xBF\xBD" "4e4",
                   "callsign " + j["flights"][0]["callsign"].dump() + ", icao24 " + j["flights"][0]["icao24"].dump()); }},
  {"invalid_utf8_file_names", false, [](const Env& e) {
     Write(e, "in/a_good.csv", ToCsv(Base(e)));
     Write(e, "in/b_\xFF.csv", ToCsv(Table{Base(e).header, {}}));             // skipped: header only
     Table mixed = Base(e);
     for (size_t i = 120; i < mixed.rows.size(); ++i) mixed.rows[i][kType] = "B7\xFF" "8";
     Write(e, "in/c_mixed\xE9.csv", ToCsv(mixed));                             // skipped: the message quotes the bytes
     return Args(e.dir / "in", {}); },
   0, R"(skipped .*b_.*\.csv:1: header only)", Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1, 2)(e, r, j);
     if (!s.empty()) return s;
     const std::string skipped = j["skipped"].dump();
     return Expect(skipped.find("b_\xEF\xBF\xBD.csv") != std::string::npos &&
                   skipped.find("c_mixed\xEF\xBF\xBD.csv") != std::string::npos &&
                   skipped.find("B7\xEF\xBF\xBD" "8") != std::string::npos, "skipped entries " + skipped); }},

  // ---- what a run may be made to read
  {"symlink_loop_in_directory", false, [](const Env& e) {  // was: internal error
     Write(e, "in/a_good.csv", ToCsv(Base(e)));
     fs::create_symlink("loop.csv", e.dir / "in" / "loop.csv");
     return Args(e.dir / "in", {}); },
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1)(e, r, j);
     return s.empty() ? Expect(std::regex_search(j["notes"].dump(), std::regex("loop\\.csv: skipped")), "notes " + j["notes"].dump()) : s; }},
  {"fifo_input", false, [](const Env& e) {  // was: hangs, deaf to SIGINT/SIGTERM
     fs::create_directories(e.dir);
     if (::mkfifo((e.dir / "pipe.csv").c_str(), 0600) != 0) throw SkipCase("mkfifo failed");
     return Args(e.dir / "pipe.csv"); },
   66, R"(pipe\.csv: not a regular file)", Kept::kNoSummary, [](const Env&, const Run& r, const json&) {
     return Expect(r.seconds < 10, "took " + std::to_string(r.seconds) + " s"); }},
  {"dev_zero_input", false, [](const Env&) { return Args("/dev/zero"); },  // was: read until memory ran out
   66, R"(/dev/zero: not a regular file)", Kept::kNoSummary, [](const Env&, const Run& r, const json&) {
     return Expect(r.max_rss_kb < 200 * 1024, "peak RSS " + std::to_string(r.max_rss_kb) + " kB"); }},
  {"header_100000_columns", false, [](const Env& e) {  // was: tens of seconds (quadratic)
     std::string h = "timestamp,altitude,groundspeed";
     for (int i = 0; i < 100000; ++i) h += ",c" + std::to_string(i);
     return Args(Write(e, "wide.csv", h + "\n1,2,3\n")); },
   65, R"(wide\.csv:1: header has 100003 columns \(limit 1000\))", Kept::kNoSummary, [](const Env&, const Run& r, const json&) {
     return Expect(r.seconds < 5 && r.err.size() < 2000, "took " + std::to_string(r.seconds) + " s, stderr " +
                   std::to_string(r.err.size()) + " bytes"); }},
  {"header_one_huge_name", false, [](const Env& e) {  // was: the whole header echoed in the message
     return Args(Write(e, "hugehdr.csv", "timestamp,altitude," + std::string(20 << 20, 'h') + "\n1,2,3\n")); },
   65, R"(hugehdr\.csv:1: header line longer than \d+ bytes)", Kept::kNoSummary, [](const Env&, const Run& r, const json&) {
     return Expect(r.err.size() < 2000, "stderr of " + std::to_string(r.err.size()) + " bytes"); }},
  {"header_many_names_echo_cut", false, [](const Env& e) {
     std::string h = "timestamp,speed";
     for (int i = 0; i < 900; ++i) h += ",column_number_" + std::to_string(i);
     return Args(Write(e, "noalt.csv", h + "\n")); },
   65, R"(noalt\.csv:1: missing required columns altitude, a speed \(groundspeed, TAS or CAS\); columns found: timestamp, speed, column_number_0, .*\.\.\.)",
   Kept::kNoSummary, [](const Env&, const Run& r, const json&) {
     return Expect(r.err.size() < 2000, "stderr of " + std::to_string(r.err.size()) + " bytes"); }},
  {"file_over_size_limit", false, Edited("big.csv", [](Table& t) {
     const auto rows = t.rows; for (int k = 0; k < 40; ++k) t.rows.insert(t.rows.end(), rows.begin(), rows.end()); },
     {"--type", "A319", "--max-file-mb", "1"}),
   65, R"(big\.csv: file larger than the limit of 1 MiB \(ste_fit --max-file-mb raises it\))", Kept::kNoSummary, nullptr},
  {"file_under_raised_size_limit", false, Edited("small.csv", [](Table&) {}, {"--type", "A319", "--max-file-mb", "2"}),
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"manifest_absolute_path", false, [](const Env& e) {  // was: any readable file read, its first line published
     return std::vector<std::string>{"--manifest", Write(e, "manifest.csv", "file,typecode\n/etc/passwd,A319\n").string()}; },
   65, R"(manifest\.csv:2:1: absolute path '/etc/passwd' refused .*--allow-outside-manifest)", Kept::kNoSummary,
   [](const Env&, const Run& r, const json&) { return Expect(r.err.find("root") == std::string::npos, "file content echoed"); }},
  {"manifest_parent_path", false, [](const Env& e) {
     Write(e, "flight.csv", ToCsv(Base(e)));
     return std::vector<std::string>{"--manifest", Write(e, "sub/manifest.csv", "file,typecode\n../flight.csv,A319\n").string()}; },
   65, R"(manifest\.csv:2:1: path '\.\./flight\.csv' leaves the manifest's folder)", Kept::kNoSummary, nullptr},
  {"manifest_parent_path_allowed", false, [](const Env& e) {
     Write(e, "flight.csv", ToCsv(Base(e)));
     return std::vector<std::string>{"--manifest", Write(e, "sub/manifest.csv", "file,typecode\n../flight.csv,A319\n").string(),
                                     "--allow-outside-manifest"}; },
   0, nullptr, Kept::kSummary, Fitted(1)},
  {"not_a_trajectory_not_echoed", false, [](const Env& e) {
     return Args(Write(e, "in/secret.csv", "root:$6$s3cr3tHash:19000:0:99999:7:::\nbin:*:19000:0:99999:7:::\n")); },
   65, R"(secret\.csv:1: missing required columns .*the first line does not look like column names)", Kept::kNoSummary,
   [](const Env&, const Run& r, const json&) { return Expect(r.err.find("s3cr3t") == std::string::npos, "file content echoed"); }},

  // ---- one climb given several times
  // Two aircraft in one file, their rows interleaved (the second 3,000 ft higher, 0.5 deg
  // north, half a second later): with icao24 only the first aircraft's rows are used (was:
  // fitted as one climb, C_D0 0.06, exit 0); without it the file is refused.
  {"two_aircraft_interleaved_icao24", false, [](const Env& e) {
     return Args(Write(e, "interleaved.csv", ToCsv(Interleaved(Base(e), true)))); },
   0, nullptr, Kept::kSummary, Dropped("another aircraft (icao24 other than the file's first)", 298)},
  {"two_aircraft_interleaved_no_icao24", false, [](const Env& e) {
     return Args(Write(e, "interleaved.csv", ToCsv(Interleaved(Base(e), false)))); },
   65, R"(interleaved\.csv:[0-9]+: the altitude or position jumps between consecutive rows in [0-9]+ of [0-9]+ pairs.*two or more aircraft interleaved)",
   Kept::kNoSummary, nullptr},
  {"eight_copies_without_icao24", false, [](const Env& e) {  // was: fitted as eight flights
     Table t = Base(e);
     t.header.erase(t.header.begin() + kIcao);
     for (auto& r : t.rows) r.erase(r.begin() + kIcao);
     for (int i = 0; i < 8; ++i) Write(e, "in/copy" + std::to_string(i) + ".csv", ToCsv(t));
     return Args(e.dir / "in"); },
   0, nullptr, Kept::kSummary, [](const Env& e, const Run& r, const json& j) {
     std::string s = Fitted(1, 7)(e, r, j);
     if (!s.empty()) return s;
     for (const auto& k : j["skipped"])
       if (k["reason"].get<std::string>().find("identical timestamps and altitudes") == std::string::npos || k["error_kind"] != "none")
         return "skipped entry " + k.dump();
     return std::string(); }},

  // ---- size
  {"five_million_rows", true, nullptr /* see FiveMillionRows */, 0, nullptr, Kept::kSummary, nullptr},
  };
  // clang-format on
  return kCases;
}

// 5,000,000 rows: the reference climb, then level flight at 12,875 ft at 1 s, written here
// (about 230 MB; removed afterwards). Peak RSS of ste_fit is measured with wait4().
constexpr long kBigRows = 5000000;
constexpr double kMaxBytesPerRow = 200.0;  // asserted bound; measured 134 bytes/row (637 MiB) in Release

std::vector<std::string> FiveMillionRows(const Env& e) {
  const Table base = Base(e);
  const fs::path p = e.dir / "big.csv";
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  std::vector<char> buf(1 << 20);
  out.rdbuf()->pubsetbuf(buf.data(), static_cast<std::streamsize>(buf.size()));
  out << "timestamp,typecode,altitude,groundspeed,vertical_rate\n";
  long long t = Epoch(base.rows[0][kTs]);
  long rows = 0;
  for (const auto& r : base.rows) {
    out << Epoch(r[kTs]) << ",A319," << r[kAlt] << ',' << r[kGs] << ',' << r[kVr] << '\n';
    t = Epoch(r[kTs]);
    ++rows;
  }
  char line[96];
  for (; rows < kBigRows; ++rows) {
    ++t;
    const int n = std::snprintf(line, sizeof line, "%lld,A319,%.1f,%.1f,%.1f\n", t, 12875.0 + 25.0 * (rows % 3),
                                400.0 + (rows % 7), 0.0);
    out.write(line, n);
  }
  if (!out) throw std::runtime_error("cannot write " + p.string());
  return Args(p, {"--quiet"});
}

int RunCase(const Case& c, const Env& env) {
  fs::remove_all(env.dir);
  fs::create_directories(env.dir);
  std::vector<std::string> args = c.setup ? c.setup(env) : FiveMillionRows(env);
  // MAP only: the suite is about input handling, and sampling would cost minutes.
  if (std::find(args.begin(), args.end(), "--map-only") == args.end()) args.push_back("--map-only");
  if (std::find(args.begin(), args.end(), "--out") == args.end()) {
    args.push_back("--out");
    args.push_back(env.Out().string());
  }
  std::cout << "ste_fit";
  for (const auto& a : args) std::cout << ' ' << (a.size() > 200 ? a.substr(0, 200) + "..." : a);
  std::cout << "\n";
  const Run r = RunTool(env, args);
  std::cout << "exit " << r.exit_code << " in " << r.seconds << " s, peak RSS " << r.max_rss_kb << " kB\n"
            << "--- stderr\n" << r.err << "--- stdout (first 2000 chars)\n" << r.out.substr(0, 2000) << "---\n";
  std::vector<std::string> failures;
  if (r.exit_code != c.exit_code)
    failures.push_back("exit code " + std::to_string(r.exit_code) + ", expected " + std::to_string(c.exit_code));
  if (c.stderr_regex) {
    if (!std::regex_search(r.err, std::regex(c.stderr_regex)))
      failures.push_back(std::string("stderr does not match /") + c.stderr_regex + "/");
  } else if (r.err.find("ste_fit: ") != std::string::npos && r.err.find("ste_fit: skipped") == std::string::npos &&
             r.err.find("ste_fit: warning") == std::string::npos) {
    failures.push_back("unexpected error on stderr");
  }
  if (r.err.find("internal error") != std::string::npos || r.err.find("Sanitizer") != std::string::npos ||
      r.err.find("runtime error") != std::string::npos)
    failures.push_back("internal error / sanitizer report on stderr");
  const bool has_summary = fs::exists(env.Summary());
  json j;
  if (c.kept == Kept::kNoSummary && has_summary) failures.push_back("summary.json written although the run failed");
  if (c.kept == Kept::kSummary && !has_summary) failures.push_back("no summary.json");
  if (has_summary) {
    try {
      j = json::parse(ReadText(env.Summary()));
    } catch (const std::exception& ex) {
      failures.push_back(std::string("summary.json is not valid JSON: ") + ex.what());
    }
  }
  if (c.kept == Kept::kNoSummary && fs::exists(env.Out()) && fs::is_directory(env.Out())) {
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(env.Out(), ec))
      if (f.path().filename() != "summary.json") failures.push_back("partial output left: " + f.path().string());
  }
  if (c.check && failures.empty()) {
    const std::string s = c.check(env, r, j);
    if (!s.empty()) failures.push_back(s);
  }
  // Case-specific checks that do not fit the common pattern.
  const std::string name = c.name;
  if (!c.setup) {  // five_million_rows
    const double bytes_per_row = r.max_rss_kb * 1024.0 / kBigRows;
    std::cout << "five_million_rows: peak RSS " << r.max_rss_kb / 1024 << " MiB = " << bytes_per_row
              << " bytes/row, " << r.seconds << " s\n";
    if (bytes_per_row > kMaxBytesPerRow)
      failures.push_back("peak RSS " + std::to_string(bytes_per_row) + " bytes/row > bound " +
                         std::to_string(kMaxBytesPerRow));
    if (!j.is_null() && j["flights"].size() == 1 && j["flights"][0]["rows_read"] != kBigRows)
      failures.push_back("rows_read " + j["flights"][0]["rows_read"].dump());
    fs::remove(env.dir / "big.csv");
  }
  for (const auto& f : failures) std::cout << "FAIL " << c.name << ": " << f << "\n";
  if (failures.empty()) std::cout << "PASS " << c.name << "\n";
  return failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--list") {
    for (const auto& c : Cases()) std::cout << c.name << (c.slow ? " slow" : "") << "\n";
    return 0;
  }
  if (argc != 5) {
    std::cerr << "usage: ste_cli_bad_inputs <case> <ste_fit> <scratch-dir> <data-dir> | --list\n";
    return 2;
  }
  const std::string name = argv[1];
  for (const auto& c : Cases()) {
    if (name != c.name) continue;
    try {
      return RunCase(c, Env{argv[2], argv[3], argv[4]});
    } catch (const SkipCase& e) {
      std::cout << "SKIP " << name << ": " << e.what() << "\n";
      return 77;
    } catch (const std::exception& e) {
      std::cerr << "driver error: " << e.what() << "\n";
      return 2;
    }
  }
  std::cerr << "unknown case '" << name << "'\n";
  return 2;
}
