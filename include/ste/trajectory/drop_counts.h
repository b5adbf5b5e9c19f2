// Why rows and grid points of a flight were dropped, counted. Each count has a
// code, which programs and tests compare, and a reason, the text users read:
// it names the threshold that was applied (a spike limit scaled by the outlier
// threshold, the gap length chosen), so one code can have several reasons.
//
//   DropCounts d;
//   d.Add(DropCode::kMissingTime, "missing time");
//   d.Count(DropCode::kMissingTime);        // 1
//   for (const auto& [reason, e] : d) ...   // e.code, e.count; in reason order
#pragma once

#include <map>
#include <string>

namespace ste::trajectory {

enum class DropCode {
  // Rows the reader could not use.
  kLineTooLong,
  kMalformedRow,        // binary data, an unterminated quote, a quoted field too long
  kWrongFieldCount,
  kAnotherAircraft,     // an icao24 other than the file's first
  kMissingTimestamp,
  kInvalidTimestamp,
  kNonNumericCell,      // a required column's cell that is not a number
  kDuplicateTimestamp,
  // Rows outside the physical domain of a transport aircraft in a climb.
  kMissingValue,        // no time, altitude or speed
  kOutOfRange,          // altitude, speed, vertical rate, temperature or roll out of range
  kOutlier,             // a spike or jump against running medians
  // Grid points of the uniform grid.
  kGridGap,             // in a gap longer than the gap limit
  kOutsideKeptPiece,    // outside the longest gap-free (or clean) piece
  kTooFewSamples,       // without enough samples for the local fit
  kSteeperThanAirspeed, // |vs| >= airspeed
  kLiftBeyondAnyWing,   // a lift coefficient no transport wing flies, at OEW
  kHighLiftDevices,     // flown with flaps or slats out
};

// The code's name as written in summary.json ("missing_value", ...).
const char* DropCodeName(DropCode code);

class DropCounts {
 public:
  struct Entry {
    DropCode code;
    int count = 0;
  };

  // Counts n more under `reason`, which keeps the code it was first counted with.
  void Add(DropCode code, const std::string& reason, int n = 1);

  // The count under all reasons of `code`.
  int Count(DropCode code) const;
  // The count under `reason` (0 if none), and whether there is one.
  int CountOf(const std::string& reason) const;
  bool Has(const std::string& reason) const { return by_reason_.count(reason) > 0; }

  bool empty() const { return by_reason_.empty(); }
  size_t size() const { return by_reason_.size(); }
  auto begin() const { return by_reason_.begin(); }
  auto end() const { return by_reason_.end(); }

 private:
  std::map<std::string, Entry> by_reason_;
};

}  // namespace ste::trajectory
