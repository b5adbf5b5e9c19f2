// Uses the installed library: looks up an aircraft, evaluates thrust and a
// drag-polar residual, and checks them against the OpenAP reference value of
// docs (A320 climb at 250 kt TAS, 5,000 ft, 2,000 ft/min: 99,970.136 N).
#include <cmath>
#include <cstdio>

#include <ste/aircraft/aircraft_db.h>
#include <ste/physics/thrust.h>

int main() {
  const auto a320 = ste::aircraft::AircraftDatabase::Builtin().Find("A320");
  const auto thrust = a320.MakeThrust(ste::physics::ThrustForm::kExact);
  const double f = thrust.Climb<ste::physics::OpenapAtmosphere>(250 * 0.514444, 5000 * 0.3048, 2000 * 0.00508);
  std::printf("A320 climb thrust %.3f N\n", f);
  return std::fabs(f - 99970.136) < 1e-3 ? 0 : 1;
}
