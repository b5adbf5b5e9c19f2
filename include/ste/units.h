// Unit conversion factors. SI is used everywhere inside the engine; these are
// applied only at the input/output boundary (io/, apps/).
#pragma once

namespace ste::units {
inline constexpr double kKnot_mps = 0.514444;      // 1 kt in m/s (OpenAP's factor)
inline constexpr double kFoot_m = 0.3048;          // 1 ft in m (exact)
inline constexpr double kFootPerMinute_mps = 0.00508;  // 1 ft/min in m/s (exact)
inline constexpr double kDeg_rad = 0.017453292519943295;
inline constexpr double kPi = 3.14159265358979323846;
}  // namespace ste::units
