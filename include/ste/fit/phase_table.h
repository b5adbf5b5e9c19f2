// The drag-polar table for all flight phases (the paper's Table VIII): clean
// C_D0 from a fit plus flap increments per phase (section IV-C) and landing-gear
// increments (eq. 7, K_uc of Table IV) where the gear is down; k and e as fitted
// (the paper keeps k for every configuration). The increments are constants, so
// each phase's sd is the clean C_D0's sd.
//
//   fit::PhaseRow row = fit::MakePhaseRow(spec, cd0, cd0_sd, k, k_sd, e, e_sd, n_flights, {});
//   std::string csv = fit::PhaseTableCsv({row});
#pragma once

#include <string>
#include <vector>

#include "ste/aircraft/aircraft_db.h"

namespace ste::fit {

struct PhaseIncrements {
  // Flap Delta C_D0 per phase (paper section IV-C).
  double flap_takeoff = 0.03, flap_initial_climb = 0.02, flap_approach = 0.03, flap_landing = 0.08;
  // K_uc of eq. 7 (Table IV): flaps up (taxi), medium (take-off), full (landing).
  double kuc_taxi = 5.8e-5, kuc_takeoff = 4.5e-5, kuc_landing = 3.16e-5;
};

// Eq. 7: Delta C_D,gear = (W / S) K_uc m_max^-0.215 with W = MTOW g [N], S [m^2], m_max = MTOW [kg].
double GearDragIncrement(const aircraft::AircraftSpec& ac, double k_uc);

// Where a row's numbers come from.
enum class EstimateSource {
  kPosterior,  // the posterior means and sds
  kMap,        // the MAP point with its Laplace sds
  kFailed,     // a MAP that did not converge, unsampled: no numbers
};
// "posterior", "map", "failed", as written to the tables.
const char* ToString(EstimateSource source);

struct PhaseRow {
  std::string typecode;
  int n_flights = 0;
  EstimateSource source = EstimateSource::kMap;
  double cd0_clean = 0, cd0_taxi = 0, cd0_to = 0, cd0_ic = 0, cd0_ap = 0, cd0_ld = 0;
  double cd0_sd = 0;  // the same for every phase
  double k = 0, k_sd = 0, e = 0, e_sd = 0;
  double gear_taxi = 0, gear_to = 0, gear_ld = 0;  // the increments used
  // Why the row is not a polar to trust ("; "-separated reasons, see
  // PolarCaveats in pipeline.h); empty when nothing is wrong.
  std::string warning;
};

PhaseRow MakePhaseRow(const aircraft::AircraftSpec& ac, double cd0, double cd0_sd, double k, double k_sd, double e,
                      double e_sd, int n_flights, const PhaseIncrements& inc,
                      EstimateSource source = EstimateSource::kMap);

// CSV columns: typecode, n_flights, source, cd0_clean, cd0_taxi, cd0_to, cd0_ic, cd0_ap, cd0_ld, k, e,
// then cd0_sd, k_sd, e_sd, the gear increments and warning.
std::string PhaseTableCsv(const std::vector<PhaseRow>& rows);
// {"schema_version": 1, "rows": [...]}, one object per row with the same values.
std::string PhaseTableJson(const std::vector<PhaseRow>& rows);

}  // namespace ste::fit
