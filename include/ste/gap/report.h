// The diagnosis as files: gap.json (schema in the README, "ste_gap") and a
// Markdown report for people.
#pragma once

#include <string>

#include "ste/gap/diagnose.h"

namespace ste::gap {

std::string GapJson(const GapReport& r);
std::string GapMarkdown(const GapReport& r);

}  // namespace ste::gap
