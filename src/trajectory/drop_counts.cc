#include "ste/trajectory/drop_counts.h"

namespace ste::trajectory {

const char* DropCodeName(DropCode code) {
  switch (code) {
    case DropCode::kLineTooLong: return "line_too_long";
    case DropCode::kMalformedRow: return "malformed_row";
    case DropCode::kWrongFieldCount: return "wrong_field_count";
    case DropCode::kAnotherAircraft: return "another_aircraft";
    case DropCode::kMissingTimestamp: return "missing_timestamp";
    case DropCode::kInvalidTimestamp: return "invalid_timestamp";
    case DropCode::kNonNumericCell: return "non_numeric_cell";
    case DropCode::kDuplicateTimestamp: return "duplicate_timestamp";
    case DropCode::kMissingValue: return "missing_value";
    case DropCode::kOutOfRange: return "out_of_range";
    case DropCode::kOutlier: return "outlier";
    case DropCode::kGridGap: return "grid_gap";
    case DropCode::kOutsideKeptPiece: return "outside_kept_piece";
    case DropCode::kTooFewSamples: return "too_few_samples";
    case DropCode::kSteeperThanAirspeed: return "steeper_than_airspeed";
    case DropCode::kLiftBeyondAnyWing: return "lift_beyond_any_wing";
    case DropCode::kHighLiftDevices: return "high_lift_devices";
  }
  return "unknown";
}

void DropCounts::Add(DropCode code, const std::string& reason, int n) {
  auto [it, inserted] = by_reason_.try_emplace(reason, Entry{code, 0});
  it->second.count += n;
}

int DropCounts::Count(DropCode code) const {
  int n = 0;
  for (const auto& [reason, e] : by_reason_)
    if (e.code == code) n += e.count;
  return n;
}

int DropCounts::CountOf(const std::string& reason) const {
  const auto it = by_reason_.find(reason);
  return it == by_reason_.end() ? 0 : it->second.count;
}

}  // namespace ste::trajectory
