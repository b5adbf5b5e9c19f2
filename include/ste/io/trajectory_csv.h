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
//              heading [deg], temperature [K], wind_speed/windspeed [kt],
//              wind_direction/winddirection [deg, direction the wind comes from], mass [kg]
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
// cas, mach, heading, temperature, wind_speed, wind_direction, mass). Units accepted:
//   timestamp                     iso (default: ISO text or epoch seconds, detected per cell), s, ms
//   altitude, geoaltitude         ft (default), m, km
//   groundspeed, tas, cas, wind_speed   kt (default), m/s (mps), km/h (kmh), mph
//   vertical_rate                 ft/min (fpm, default), m/s (mps), ft/s (fps)
//   track, heading, wind_direction      deg (default), rad
//   temperature                   K (default), degC (C)
//   mass                          kg (default), t, lb
//
// Failure behaviour: every problem that makes the file unusable throws ste::io::DataError
// with file:line:column (1-based; column 0 = whole line) and, for a missing or unreadable
// file, exit code kExitNoInput; see ReadTrajectoryCsv.
#pragma once

#include <istream>
#include <map>
#include <string>
#include <vector>

#include "ste/io/errors.h"
#include "ste/trajectory/flight.h"

namespace ste::io {

struct CsvReadOptions {
  std::map<std::string, std::string> columns;  // our name -> header name in the file
  std::map<std::string, std::string> units;    // our name -> unit (see the table above)
  char delimiter = '\0';  // '\0' = auto-detect from the header line (comma, semicolon or tab)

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
//         "duplicate timestamp", ...); bad_cells counts cells read as missing (NaN/inf text,
//         garbage in an optional column).
// @throw DataError  kExitNoInput: file missing or unreadable, a .gz file that is not gzip data
//         or is damaged or truncated (the message names the file and zlib's reason). kExitData: empty file, header
//         only, binary data, missing required column (line 1, column 0, lists the columns
//         found), duplicated column name, no usable row (names the first offending line and
//         column), timestamp going backwards (names the line), several typecodes (names the
//         first line with the second type).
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

// Minimal RFC 4180 record reader used by the trajectory and manifest readers: quoted fields
// with delimiters, doubled quotes and line breaks, CRLF, a UTF-8 BOM on the first line.
class CsvRecordReader {
 public:
  CsvRecordReader(std::istream& in, char delimiter) : in_(in), delimiter_(delimiter) {}
  // Next record into *fields; false at end of input. line() is the record's first line
  // (1-based). Blank lines are returned as a single empty field.
  bool Next(std::vector<std::string>* fields);
  int line() const { return record_line_; }
  void set_delimiter(char d) { delimiter_ = d; }
  // Reads the first raw line (BOM removed, CR stripped) without splitting it, so the
  // caller can sniff the delimiter; the next Next() call splits this line.
  bool PeekFirstLine(std::string* text);
  bool unterminated_quote() const { return unterminated_quote_; }

 private:
  bool ReadLine(std::string* s);
  std::istream& in_;
  char delimiter_;
  int next_line_ = 1, record_line_ = 0;
  bool have_pending_ = false, unterminated_quote_ = false;
  std::string pending_;
};

// Delimiter of a header line: the most frequent of ',', ';', '\t' outside quotes (',' if none).
char DetectDelimiter(const std::string& header_line);

}  // namespace ste::io
