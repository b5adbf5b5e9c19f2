// PNG plots of a sim-to-real gap diagnosis (`ste_gap --plots`), drawn by
// gnuplot (optional run-time tool, Debian package gnuplot-nox) with the same
// machinery as ste_fit's plots:
//   misfit_altitude.png  mean misfit per step in 500 ft altitude bands: the data under the base
//                        model, with the verdict's effects, and the simulated reference; the base
//                        model's per-step misfits as points
//   where.png            the most concentrated groups of the where-ranking: share of the gap
//                        against share of the steps
//   candidates.png       per candidate: cross-validated score and gain per step (+- se), with
//                        the thresholds of the verdict; the verdict's effects highlighted
//
//   internal::PlotResult p = gap::WriteGapPlots(report, "out/gap");
//   if (!p.error.empty()) std::cerr << p.error << "\n";   // the diagnosis stays valid
#pragma once

#include <string>

#include "ste/gap/diagnose.h"
#include "ste/plots/gnuplot.h"

namespace ste::gap {

// Never throws for a missing tool or a failed plot: the result says so.
internal::PlotResult WriteGapPlots(const GapReport& r, const std::string& dir);

}  // namespace ste::gap
