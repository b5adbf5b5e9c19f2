// --fuel-flow, the same on ste_fit and ste_gap: what a fuelflow column holds
// (fit::FitRequest::FuelFlowConvention). CLI11 parses it after the callback is
// set, so the value is applied through the callback, not copied afterwards.
#pragma once

#include <CLI/CLI.hpp>

#include "ste/fit/pipeline.h"

namespace ste::cli {

inline void AddFuelFlowOption(CLI::App& app, fit::FitRequest* req) {
  app.add_option_function<std::string>(
         "--fuel-flow", [req](const std::string& v) { fit::ParseFuelFlowConvention(v, &req->fuel_flow); },
         "What a fuelflow column (kg/h) holds: per-engine or total; the recorded burn then sets each flight's "
         "mass loss and ties the masses of a whole flight's phases. ignore: not used. Unstated, the column is "
         "not used and a warning says so")
      ->check(CLI::IsMember({"per-engine", "total", "ignore"}));
}

}  // namespace ste::cli
