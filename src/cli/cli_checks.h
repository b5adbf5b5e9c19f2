// Command-line checks shared by the tools (CLI11 validators). A failed check is a usage
// error (exit 64) whose message names the option, as CLI11 prefixes it with the option name.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>
#include <string>

namespace ste::cli {

// A seed is a decimal integer in [0, 2^64 - 1]: no sign, no wrap-around of "-1", no silent
// saturation of a number with too many digits.
inline CLI::Validator SeedCheck() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        uint64_t v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec != std::errc() || end != s.data() + s.size())
          return "seed '" + s + "' must be a whole number from 0 to 18446744073709551615";
        return "";
      },
      "SEED");
}

// NAME=VALUE with both parts non-empty; with take-one-value-per-occurrence this keeps an
// input file that follows the option from being read as its value.
inline CLI::Validator NameValueCheck() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const size_t eq = s.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
          return "expected name=value, got '" + s + "'";
        return "";
      },
      "NAME=VALUE");
}

// A path that is not empty: `--out ""` would otherwise mean "no output" to one
// tool and "the working directory" to another.
inline CLI::Validator NonEmptyPath() {
  return CLI::Validator(
      [](std::string& s) -> std::string { return s.empty() ? "an empty path; give a directory" : ""; }, "DIR");
}

}  // namespace ste::cli
