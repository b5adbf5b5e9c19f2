// The JSON files the tools write (summary.json, gap.json, truth.json, ...):
// an integer `schema_version` as the first key, then the keys in name order
// (as nlohmann::json keeps them). The version changes when a file's layout
// changes in a way a reader must know about (a key renamed, removed or given
// another meaning); adding a key keeps it.
//
//   nlohmann::json j;  j["typecode"] = "B744";
//   io::WriteFileAtomically(path, ste::internal::VersionedJson(j, 2));
#pragma once

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

namespace ste::internal {

constexpr int kJsonSchemaVersion = 1;

// `object` with schema_version first, as text with `indent` spaces and a final newline.
// Text that is not UTF-8 (a file name, a callsign or a cell quoted from an input)
// is written with U+FFFD for each invalid byte, in keys and values alike, so no
// input can stop a run at its output (nlohmann's type_error 316).
// @throw std::invalid_argument if `object` is not a JSON object.
inline std::string VersionedJson(const nlohmann::json& object, int indent) {
  if (!object.is_object()) throw std::invalid_argument("VersionedJson: the top level must be a JSON object");
  nlohmann::ordered_json out;
  out["schema_version"] = kJsonSchemaVersion;
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (it.key() == "schema_version") continue;
    out[it.key()] = nlohmann::ordered_json(it.value());
  }
  return out.dump(indent, ' ', /*ensure_ascii=*/false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace ste::internal
