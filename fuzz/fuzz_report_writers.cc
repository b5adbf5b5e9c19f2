// libFuzzer target: the JSON and Markdown/CSV writers with arbitrary text from
// inputs (file names, callsigns, icao24, typecodes, notes quoting cells). The
// input is split at NUL bytes into texts that fill every text field of a gap
// report, a held-out check and a drag-polar row. Checked: nothing throws, every
// JSON document parses back, and every output is valid UTF-8 (invalid bytes
// become U+FFFD), so no text from a file can break or corrupt an output.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "ste/fit/phase_table.h"
#include "ste/gap/report.h"
#include "internal/text.h"

namespace {

// Strict UTF-8 (no overlongs, no surrogates, at most U+10FFFF).
bool IsValidUtf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    uint32_t cp = n == 1 ? c : n == 2 ? c & 0x1F : n == 3 ? c & 0x0F : c & 0x07;
    for (size_t k = 1; k < n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d >> 6) != 0x2) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    if ((n == 2 && cp < 0x80) || (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000) || cp > 0x10FFFF ||
        (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += n;
  }
  return true;
}

void Require(bool ok) {
  if (!ok) std::abort();
}

void CheckJson(const std::string& text) {
  Require(IsValidUtf8(text));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  Require(!j.is_discarded());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> texts(1);
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == 0 && texts.size() < 16) texts.emplace_back();
    else texts.back().push_back(static_cast<char>(data[i]));
  }
  auto text = [&](size_t i) -> const std::string& { return texts[i % texts.size()]; };

  Require(IsValidUtf8(ste::internal::ToValidUtf8(text(0))));
  const std::string cut = ste::internal::ShortPrefix(text(1), 40);
  Require(cut.size() <= 40 + 3);

  ste::gap::GapReport r;
  r.typecode = text(2);
  r.flight_names = {text(0), text(3)};
  r.notes = {{ste::gap::NoteCode::kReferencePolar, text(4), text(5)}};
  ste::gap::WhereEntry w;
  w.dimension = text(6);
  w.range = text(7);
  r.where = {w};
  ste::gap::Candidate c;
  c.effect = text(8);
  c.note = text(9);
  r.candidates = {c};
  r.combination = {c};
  ste::gap::WindCheck wc;
  wc.file = text(10);
  wc.note = text(11);
  r.wind_checks = {wc};
  r.verdict = {text(12)};
  r.verdict_basis = static_cast<ste::gap::VerdictBasis>(text(13).size() % 4);  // a code now, not text
  r.reference_polar.note = text(14);
  CheckJson(ste::gap::GapJson(r));
  Require(IsValidUtf8(ste::gap::GapMarkdown(r, {text(15)})));

  ste::gap::HoldoutResult h;
  h.typecode = text(2);
  h.notes = {{ste::gap::NoteCode::kSelectionUnstable, text(4), text(8)}};
  CheckJson(ste::gap::HoldoutJson(h));
  Require(IsValidUtf8(ste::gap::HoldoutMarkdown(h)));

  ste::fit::PhaseRow row;
  row.typecode = text(2);
  row.source = static_cast<ste::fit::EstimateSource>(text(13).size() % 3);  // a code, not text
  row.warning = text(5);
  CheckJson(ste::fit::PhaseTableJson({row}));
  Require(IsValidUtf8(ste::fit::PhaseTableCsv({row})));
  return 0;
}
