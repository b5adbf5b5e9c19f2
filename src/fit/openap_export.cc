// OpenAP drag-polar YAML of a fitted polar; see include/ste/fit/openap_export.h.
#include "ste/fit/openap_export.h"

#include <cctype>
#include <cmath>
#include <cstdio>

namespace ste::fit {
namespace {

// Fixed decimals: YAML 1.1 readers (PyYAML) take "1e-05" for a string.
std::string Value(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

std::string Sd(double sd) {
  if (!std::isfinite(sd)) return "sd not available";
  char buf[64];
  std::snprintf(buf, sizeof buf, "sd %.2g", sd);
  return buf;
}

// A plain scalar where it is one, else a double-quoted string.
std::string Scalar(const std::string& s) {
  bool plain = !s.empty() && std::isalnum(static_cast<unsigned char>(s[0]));
  for (char c : s)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == ' ' || c == '-' || c == '.' || c == '/' ||
                      c == '(' || c == ')' || c == '_');
  if (plain) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

}  // namespace

std::string OpenapDragPolarFileName(const std::string& typecode) {
  std::string name;
  for (char c : typecode) name += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name + ".yml";
}

std::string OpenapDragPolarYaml(const PhaseRow& row, const std::string& aircraft_name, const std::string& generator) {
  const bool posterior = row.source == EstimateSource::kPosterior;
  const std::string source = posterior ? "posterior mean" : "MAP, Laplace";
  std::string y;
  y += "# Clean drag polar of the " + row.typecode + " fitted by " + generator + " from " +
       std::to_string(row.n_flights) + (row.n_flights == 1 ? " flight" : " flights") + " (" +
       (posterior ? "posterior mean and sd" : "MAP point and Laplace sd") + ").\n";
  y += "# Only the clean configuration is estimated: OpenAP's gears and flaps entries are not given here.\n";
  y += "aircraft: " + Scalar(aircraft_name.empty() ? row.typecode : aircraft_name) + "\n\n";
  y += "clean:\n";
  y += "  cd0:         " + Value(row.cd0_clean) + "   # " + source + ", " + Sd(row.cd0_sd) + "\n";
  y += "  k:           " + Value(row.k) + "   # " + source + ", " + Sd(row.k_sd) + "\n";
  y += "  e:           " + Value(row.e) + "   # " + source + ", " + Sd(row.e_sd) + "\n";
  return y;
}

}  // namespace ste::fit
