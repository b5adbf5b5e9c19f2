#include "internal/csv_table.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ste/io/errors.h"

namespace ste::internal {
namespace {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

int CsvTable::Column(const std::string& col) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == col) return static_cast<int>(i);
  throw io::DataError(name, 1, 0, "missing column '" + col + "'");
}

bool CsvTable::HasColumn(const std::string& col) const {
  for (const auto& h : header)
    if (h == col) return true;
  return false;
}

const std::string& CsvTable::Cell(size_t row, const std::string& col) const {
  return rows.at(row).at(Column(col));
}

double CsvTable::Number(size_t row, const std::string& col, double fallback) const {
  const std::string& s = Cell(row, col);
  if (s.empty()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0')
    throw io::DataError(name, lines[row], Column(col) + 1, "'" + s + "' in column '" + col + "' is not a number");
  return v;
}

CsvTable ParseCsvTable(const std::string& text, const std::string& name) {
  CsvTable t;
  t.name = name;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    if (line.empty() || line == "\r") continue;
    auto fields = SplitCsvLine(line);
    if (t.header.empty()) {
      t.header = std::move(fields);
      continue;
    }
    if (fields.size() != t.header.size())
      throw io::DataError(name, line_no, 0,
                          "row has " + std::to_string(fields.size()) + " fields, header has " +
                              std::to_string(t.header.size()));
    t.rows.push_back(std::move(fields));
    t.lines.push_back(line_no);
  }
  if (t.header.empty()) throw io::DataError(name, 0, 0, "empty table");
  return t;
}

CsvTable ReadCsvTable(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::DataError(path, 0, 0, "cannot open file", io::ErrorKind::kNoInput);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseCsvTable(ss.str(), path);
}

}  // namespace ste::internal
