// Reading trajectory CSV files (the `traffic` library / OpenSky export) into a
// RawTrajectory in SI units.
//
//   ste::io::CsvReadOptions opts;
//   std::string why;
//   if (!opts.AddColumnSpec("altitude=ALT_STD_FT", &why) || !opts.AddUnitSpec("altitude=m", &why)) ...
//   ste::trajectory::RawTrajectory raw = ste::io::ReadTrajectoryCsv("flight.csv", opts);
//
// Columns (header names; exact match first, then case-insensitive; order free):
//   required   timestamp, altitude [ft], and a speed: groundspeed [kt] and/or TAS (tas) [kt]
//   optional   vertical_rate [ft/min], track [deg], typecode, icao24, callsign,
//              latitude, longitude [deg], geoaltitude [ft], IAS/CAS/cas [kt], Mach/mach,
//              heading [deg], roll/bank [deg], temperature [K], wind_speed/windspeed [kt],
//              wind_direction/winddirection [deg, direction the wind comes from], mass [kg],
//              fuelflow/fuel_flow [kg/h, as recorded: per engine or total, see
//              PreprocessOptions::fuel_flow_engines]
//   anything else is ignored.
// timestamp: ISO 8601 ("2018-05-30 15:21:38+00:00", "T" separator, "Z", fractional
// seconds, any +hh:mm / -hh:mm / +hhmm / +hh offset, converted to UTC; no offset = UTC)
// or epoch seconds (integer or fractional).
//
// Option syntax (what `--column` / `--unit` on the command line pass through):
//   column spec  "<our name>=<header name in the file>"   e.g. "altitude=ALTI_STD_FT", "tas=TRUE_AIR_SPD_KT"
//   unit spec    "<our name>=<unit>"                       e.g. "altitude=m", "groundspeed=km/h"
// Our names are the column names above in lower case (timestamp, altitude, groundspeed,
// vertical_rate, track, typecode, icao24, callsign, latitude, longitude, geoaltitude, tas,
// cas, mach, heading, roll, temperature, wind_speed, wind_direction, mass, fuelflow). Units accepted:
//   timestamp                     iso (default: ISO text or epoch seconds, detected per cell), s, ms
//   altitude, geoaltitude         ft (default), m, km
//   groundspeed, tas, cas, wind_speed   kt (default), m/s (mps), km/h (kmh), mph
//   vertical_rate                 ft/min (fpm, default), m/s (mps), ft/s (fps)
//   track, heading, roll, wind_direction   deg (default), rad
//   temperature                   K (default), degC (C)
//   mass                          kg (default), t, lb
//   fuelflow                      kg/h (default), kg/s, lb/h, t/h
//
// Failure behaviour: every problem that makes the file unusable throws ste::io::DataError
// with file:line:column (1-based; column 0 = whole line) and, for a missing or unreadable
// file, kind ErrorKind::kNoInput; see ReadTrajectoryCsv.
#pragma once

#include <istream>
#include <map>
#include <string>
#include <vector>

#include "ste/io/errors.h"
#include "ste/trajectory/flight.h"

namespace ste::io {

// Bounds on what one input file may make the reader do (docs/ste_fit.md, "Limits").
// A file of 1 GiB is some 20 million rows of 1 s ADS-B, months of one aircraft: far more than
// one flight, and about 5 GB of memory at the reader's cost per row.
inline constexpr unsigned long long kDefaultMaxFileBytes = 1ULL << 30;
// A trajectory row is some 100 bytes; a megabyte leaves room for any free-text column.
inline constexpr size_t kMaxLineBytes = 1 << 20;
// Exports carry a few dozen columns; more than a thousand is not a trajectory table, and
// bounding it keeps the header's handling cheap.
inline constexpr size_t kMaxColumns = 1000;
// A quoted cell holds a callsign, a type or (in a manifest) a path, never more than PATH_MAX.
inline constexpr size_t kMaxQuotedFieldBytes = 4096;

struct CsvReadOptions {
  std::map<std::string, std::string> columns;  // our name -> header name in the file
  std::map<std::string, std::string> units;    // our name -> unit (see the table above)
  char delimiter = '\0';  // '\0' = auto-detect from the header line (comma, semicolon or tab)
  // Larger files are refused (DataError naming the limit); `ste_fit --max-file-mb` raises it.
  unsigned long long max_file_bytes = kDefaultMaxFileBytes;

  // Parse "name=source" / "name=unit" and store it; false with *why on a malformed spec.
  bool AddColumnSpec(const std::string& spec, std::string* why);
  bool AddUnitSpec(const std::string& spec, std::string* why);
  // Unknown names, unknown units, a delimiter that is a quote or newline: false with *why.
  bool Validate(std::string* why) const;
};

// Our column names, in the order of the table above.
const std::vector<std::string>& TrajectoryColumnNames();

// The argument that stands for standard input, and its name in messages and outputs.
constexpr const char* kStdinArgument = "-";
constexpr const char* kStdinName = "<stdin>";
// kStdinName for kStdinArgument, else the path unchanged.
std::string InputName(const std::string& path);

// Read one trajectory file, streaming it line by line.
// @param path  file to read (kept verbatim in RawTrajectory::file and in error messages);
//              "-" reads standard input, named "<stdin>" in RawTrajectory::file and messages;
//              a name ending in ".gz" is decompressed while it is read (gzip, through zlib)
// @param opts  column map, unit overrides, delimiter; must satisfy opts.Validate()
// @return rows in file order, SI units, missing cells NaN; optional columns the file lacks
//         (including vertical_rate, track, and groundspeed when only TAS is given) are empty
//         vectors. RawTrajectory::dropped counts dropped rows by reason ("non-numeric altitude",
//         "duplicate timestamp", "line too long", "unterminated quote", ...); bad_cells counts
//         cells read as missing (NaN/inf text, garbage in an optional column).
// @throw DataError  ErrorKind::kNoInput: file missing or unreadable, not a regular file (a FIFO, a
//         device; "-" reads standard input), or a .gz file that is not gzip data or is damaged
//         or truncated (the message names the file and zlib's reason). ErrorKind::kData: a file over
//         opts.max_file_bytes, empty file, header only, binary data, a header line over
//         kMaxLineBytes or over kMaxColumns columns, missing required column (line 1, column 0,
//         lists the columns found if they look like names), duplicated column name, no usable
//         row (names the first offending line and column), timestamp going backwards (names the
//         line), several typecodes, compared case-insensitively (names the first line with the
//         second type).
// @throw std::invalid_argument  opts fails Validate().
trajectory::RawTrajectory ReadTrajectoryCsv(const std::string& path, const CsvReadOptions& opts = {});

// Same, from text in memory; `name` stands for the file name in messages.
trajectory::RawTrajectory ReadTrajectoryCsvFromString(const std::string& text, const std::string& name,
                                                      const CsvReadOptions& opts = {});

// Same, from any stream (the file reader's core).
trajectory::RawTrajectory ReadTrajectoryCsvFromStream(std::istream& in, const std::string& name,
                                                      const CsvReadOptions& opts = {});

// Parse one timestamp cell to epoch seconds (UTC); false if it is neither ISO 8601 nor a number.
bool ParseTimestamp(const std::string& text, double* epoch_s);

// Epoch seconds as ISO 8601 UTC with milliseconds, "2020-07-22T05:28:10.000Z" (rounded to
// the millisecond; ParseTimestamp reads it back). "" for a non-finite value.
std::string FormatTimestamp(double epoch_s);

// RFC 4180 record reader used by the trajectory and manifest readers: quoted fields with
// delimiters and doubled quotes, CRLF, a UTF-8 BOM on the first line. A quote opens a quoted
// section only at the start of a field; anywhere else it is a literal character. Reads are
// bounded: a line longer than kMaxLineBytes is skipped (line_too_long()), a quoted field longer
// than kMaxQuotedFieldBytes ends the record (quoted_field_too_long()), and after max_bytes bytes
// the reader stops (size_limit_hit()).
class CsvRecordReader {
 public:
  CsvRecordReader(std::istream& in, char delimiter) : in_(in), delimiter_(delimiter) {}
  // Next record into *fields; false at end of input or at the size limit. line() is the
  // record's first physical line (1-based). Blank lines are returned as a single empty field.
  bool Next(std::vector<std::string>* fields);
  int line() const { return record_line_; }
  void set_delimiter(char d) { delimiter_ = d; }
  // Whether a quoted field may run over line breaks. Off, every record is one physical line
  // and a quote left open at the end of a line makes that line's record unterminated, so a
  // stray quote cannot swallow the rows after it.
  void set_multiline_quotes(bool on) { multiline_quotes_ = on; }
  void set_max_bytes(unsigned long long n) { max_bytes_ = n; }
  // Reads the first raw line (BOM removed, CR stripped) without splitting it, so the
  // caller can sniff the delimiter; the next Next() call splits this line.
  bool PeekFirstLine(std::string* text);
  bool unterminated_quote() const { return unterminated_quote_; }
  bool quoted_field_too_long() const { return quoted_field_too_long_; }
  // The record's line was longer than kMaxLineBytes: its fields are empty, the rest of the
  // line was skipped.
  bool line_too_long() const { return line_too_long_; }
  bool size_limit_hit() const { return size_limit_hit_; }

 private:
  bool ReadLine(std::string* s, bool* too_long);
  std::istream& in_;
  char delimiter_;
  int next_line_ = 1, record_line_ = 0;
  bool have_pending_ = false, pending_too_long_ = false;
  bool unterminated_quote_ = false, quoted_field_too_long_ = false, line_too_long_ = false;
  bool multiline_quotes_ = true, size_limit_hit_ = false;
  unsigned long long max_bytes_ = kDefaultMaxFileBytes, bytes_read_ = 0;
  std::string pending_;
  std::vector<char> buffer_;
};

// Whether header fields look like column names (short, letters, digits, spaces and a little
// punctuation): messages list a header's names only then, so that the first line of a file
// that is not a table is never echoed.
bool LooksLikeColumnNames(const std::vector<std::string>& header);

// Delimiter of a header line: the most frequent of ',', ';', '\t' outside quotes (',' if none).
char DetectDelimiter(const std::string& header_line);

}  // namespace ste::io
