// report.md with plots: every image stands outside the tables (a line inside
// a markdown table ends it, and the rows after it are shown as text).
#include "ste/gap/report.h"

#include <gtest/gtest.h>

#include <sstream>

namespace ste::gap {
namespace {

TEST(GapMarkdown, ImagesStandOutsideTables) {
  GapReport r;
  r.typecode = "A320";
  r.verdict = {"none"};
  for (int i = 0; i < 3; ++i) {
    WhereEntry w;
    w.dimension = "altitude";
    w.range = std::to_string(3000 + 1000 * i) + "-" + std::to_string(4000 + 1000 * i) + " ft";
    w.steps = 10;
    r.where.push_back(w);
  }
  Candidate c;
  c.effect = "wind";
  r.candidates.push_back(c);
  const std::string md =
      GapMarkdown(r, {"out/misfit_altitude.png", "out/where.png", "out/candidates.png"});
  std::istringstream in(md);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  int images = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("![", 0) != 0) continue;
    ++images;
    // The lines next to an image are not table rows.
    if (i > 0) {
      EXPECT_NE(lines[i - 1].rfind("|", 0), 0u) << "image after a table row: " << lines[i];
    }
    if (i + 1 < lines.size()) {
      EXPECT_NE(lines[i + 1].rfind("|", 0), 0u) << "image before a table row: " << lines[i];
    }
  }
  EXPECT_EQ(images, 3) << md;
  // The where table keeps all its rows together.
  const size_t head = md.find("| dimension | range |");
  ASSERT_NE(head, std::string::npos);
  const size_t end = md.find("\n\n", head);
  ASSERT_NE(end, std::string::npos);
  const std::string table = md.substr(head, end - head);
  EXPECT_NE(table.find("5000-6000 ft"), std::string::npos) << table;
  EXPECT_EQ(table.find("!["), std::string::npos) << table;
}

}  // namespace
}  // namespace ste::gap
