// Fuel used from a recorder's fuel-flow column: the mass a flight has lost,
// without any engine model.
//
// A flight recorder measures the fuel flow of each engine; integrated over
// time it is the mass burned, which ties the masses of one flight's phases far
// more tightly than a fuel model can (model::RecordedBurn). Files give the
// flow per engine or as the total and seldom say which, so the caller states
// the number of engines each value stands for.
#pragma once

#include <vector>

#include "ste/trajectory/flight.h"

namespace ste::trajectory {

// Gaps in the fuel-flow record longer than this end what can be integrated:
// the burn across them is unknown (NaN from there on). A minute of missing
// flow is some 40 kg for a narrow-body at cruise, ten for an idle descent.
inline constexpr double kMaxFuelFlowGap_s = 60.0;

// Fuel used since the first row with a fuel flow [kg], at every row of raw:
// engines * the trapezoidal integral of raw.fuel_flow_kg_s over time. Rows
// without a reading take the value interpolated in time between their
// neighbours; rows before the first reading, and every row after a gap longer
// than max_gap_s, are NaN. Negative flows are read as missing.
// @return one value per row of raw; empty if raw has no fuel flow or engines <= 0.
std::vector<double> RecordedFuelUsed(const RawTrajectory& raw, double engines,
                                     double max_gap_s = kMaxFuelFlowGap_s);

}  // namespace ste::trajectory
