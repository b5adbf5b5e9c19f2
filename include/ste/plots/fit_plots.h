// PNG plots of one type's fit, drawn by gnuplot (an optional run-time tool,
// Debian package gnuplot-nox): the drag polar with its data cloud and band,
// Delta C_D residuals over time, and with a posterior the chain traces and
// densities, the joint C_D0-k posterior and the mass posteriors (the paper's
// Figs 4, 5, 8 and 9).
//
//   fit::PlotResult r = fit::WritePlots(tf, post.get(), "out");
//   if (!r.error.empty()) std::cerr << r.error << "\n";   // the fit stays valid
//   for (const auto& f : r.files) std::cout << f << "\n";
//
// Data go to temporary files in a private temporary directory (removed before
// returning); each plot is one gnuplot script whose PNG is written to a
// temporary name and renamed into `dir`, so a failed plot never leaves a
// half-written image under the final name.
#pragma once

#include <string>
#include <vector>

#include "ste/fit/pipeline.h"
#include "ste/fit/posterior.h"
#include "ste/plots/gnuplot.h"

namespace ste::fit {

using PlotResult = internal::PlotResult;  // files written; error (first failure and a count)

// Writes the plots of `fit` into `dir` (created if missing):
//   trace_density.png  per-chain traces and kernel densities of C_D0, e, k  (posterior only)
//   joint_cd0_k.png    posterior draws of (C_D0, k), thinned to <= 4000, MAP marked (posterior only)
//   mass.png           per-flight mass posteriors (MAP +- Laplace without a posterior) within the prior
//                      range; per-step mass median and 5-95 % band over time when the model has them
//   drag_polar.png     C_D vs C_L: per-step data cloud, MAP polar, 5-95 % band (posterior or Laplace)
//   residuals.png      Delta C_D over time per flight with +-sigma_cd
// @param posterior may be null (MAP only: drag_polar, residuals, mass).
// @return the files written and, if gnuplot is missing or a plot failed, an
//         error message. Never throws for a missing tool or a failed plot.
PlotResult WritePlots(const TypeFit& fit, const Posterior* posterior, const std::string& dir);

// The per-step points of drag_polar.png (C_L, C_D from the energy balance, at
// the MAP), grouped as the plot colours them: one group per phase, labelled,
// when the fit holds more than one phase (whole flights: what range of C_L each
// phase contributes is what separates C_D0 from k), else one unlabelled group
// per flight. Steps without a drag term or with a non-finite C_L or C_D are left out.
struct PolarCloudGroup {
  std::string label;  // "idle descent above 10,000 ft: 540 steps"; empty for a flight's group
  std::vector<double> cl, cd;
};
std::vector<PolarCloudGroup> PolarCloudGroups(const TypeFit& fit);

}  // namespace ste::fit
