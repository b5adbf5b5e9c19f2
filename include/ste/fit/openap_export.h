// A fitted clean drag polar in OpenAP's drag-polar YAML layout (the files of
// openap/data/dragpolar/, named by the lower-case type designator), so that
// OpenAP's Drag model can use the fit in place of its own polar:
//
//   aircraft: Boeing 737-800
//
//   clean:
//     cd0:         0.021346   # posterior mean, sd 0.0012
//     k:           0.041866   # posterior mean, sd 0.0031
//     e:           0.920000   # posterior mean, sd 0.04
//
// Only the clean configuration is estimated; OpenAP's `gears` and `flaps`
// entries are left out (comments at the top say so, and where the values come
// from).
//
//   std::string yml = fit::OpenapDragPolarYaml(row, "Boeing 737-800", "ste_fit 0.1.0");
//   io::WriteFileAtomically(dir + "/" + fit::OpenapDragPolarFileName(row.typecode), yml);
#pragma once

#include <string>

#include "ste/fit/phase_table.h"

namespace ste::fit {

// "<typecode in lower case>.yml", OpenAP's file name for the type.
std::string OpenapDragPolarFileName(const std::string& typecode);

// The YAML text of one type's row: cd0 (clean), k and e with six decimals,
// each with its estimate's source (row.source: posterior mean, or MAP with its
// Laplace sd) and sd as a comment.
// @param aircraft_name  the `aircraft` entry (the type designator if empty).
// @param generator      who wrote it, for the header comment.
std::string OpenapDragPolarYaml(const PhaseRow& row, const std::string& aircraft_name, const std::string& generator);

}  // namespace ste::fit
