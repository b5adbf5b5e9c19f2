// What breaks the idle-descent model, found after the MAP fit and cut out:
// drag the polar cannot explain. Speed brakes (spoilers) and a descent with
// flaps or gear out add drag that idle thrust and the clean polar do not
// have, so the energy balance implies more drag than the polar for as long as
// they are out: a run of descent steps whose Delta C_D residual stays above
// threshold_sigma sigma_cd for at least min_run_s. Their energy balance is
// left out (FlightSeries::energy_excluded; the trajectory is still fitted) and
// the MAP found again, once. Level-offs are already separate phases, and
// flaps below the clean-configuration limit are dropped by preprocessing.
//
//   fit::DescentCheck check = fit::CheckDescents(&model, &map, req.map);
#pragma once

#include <string>
#include <vector>

#include "ste/fit/map_fit.h"
#include "ste/model/ste_model.h"

namespace ste::fit {

struct DescentCheckOptions {
  double threshold_sigma = 2.5;  // the run's mean Delta C_D / sigma_cd above this
  double min_run_s = 20.0;       // shorter excursions are noise, not a device
};

struct DescentCut {
  int series = 0;                 // index of the series in the model
  double start_s = 0, end_s = 0;  // epoch times of the first and last step cut
  int steps = 0;
  double mean_excess_cd = 0;      // mean Delta C_D over the run at the first MAP point
};

struct DescentCheck {
  std::vector<DescentCut> cuts;
  bool refitted = false;
};

// The runs of unexplained drag in the idle descents of m at the parameters x.
std::vector<DescentCut> FindUnexplainedDrag(const model::SteModel& m, const std::vector<double>& x,
                                            const DescentCheckOptions& options = {});

// Finds the runs at *map's point; when there are any, marks them in the
// model's series, rebuilds *model, refits *map from its previous point and
// returns what was cut. Nothing happens to a model without an idle descent.
DescentCheck CheckDescents(model::SteModel* model, MapResult* map, const MapOptions& map_options,
                           const DescentCheckOptions& options = {});

}  // namespace ste::fit
