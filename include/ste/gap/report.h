// The diagnosis as files: gap.json (schema in docs/outputs.md) and a
// Markdown report for people; the held-out check as holdout.json and a
// Markdown section of the report.
#pragma once

#include <string>
#include <vector>

#include "ste/gap/diagnose.h"
#include "ste/gap/holdout.h"

namespace ste::gap {

std::string GapJson(const GapReport& r);
// plots: PNG file names (relative to the report) from WriteGapPlots; each one
// found among misfit_altitude.png, where.png, candidates.png is linked in its section.
std::string GapMarkdown(const GapReport& r, const std::vector<std::string>& plots = {});

std::string HoldoutJson(const HoldoutResult& h);
std::string HoldoutMarkdown(const HoldoutResult& h);

}  // namespace ste::gap
