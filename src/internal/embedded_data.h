// Data files compiled into the library (data/aircraft.csv, data/engines.csv,
// data/reference/paper_table_viii.csv).
#pragma once
#include <string_view>

namespace ste::internal {
// Text of the embedded file with that base name, empty if there is none.
std::string_view EmbeddedFile(std::string_view name);
}  // namespace ste::internal
