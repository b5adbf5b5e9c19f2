// --max-clean-cl, the same on ste_fit, ste_gap and ste_logdensity: the
// clean-configuration check of preprocessing (docs/model.md "Clean configuration").
#pragma once

#include <CLI/CLI.hpp>

#include "ste/trajectory/preprocess.h"

namespace ste::cli {

inline void AddCleanConfigOption(CLI::App& app, trajectory::PreprocessOptions* p) {
  app.add_option("--max-clean-cl", p->max_clean_lift_coefficient,
                 "Leave out grid points whose lift coefficient at MTOW exceeds this (flaps or slats out: "
                 "not the clean polar); 0 keeps them")
      ->capture_default_str();
}

}  // namespace ste::cli
