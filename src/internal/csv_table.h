// A small reader for the project's own well-formed CSV tables (aircraft,
// engines, paper tables): header + rows, quoted fields allowed. Trajectory files
// from users go through io/trajectory_csv.h, which is built for hostile input.
#pragma once

#include <string>
#include <vector>

namespace ste::internal {

struct CsvTable {
  std::string name;                 // file name, for messages
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;           // 1-based source line of each row

  // Column index of `col`; throws io::DataError if absent.
  int Column(const std::string& col) const;
  bool HasColumn(const std::string& col) const;
  const std::string& Cell(size_t row, const std::string& col) const;
  // Cell as a number; empty cell -> `fallback`; non-numeric -> io::DataError.
  double Number(size_t row, const std::string& col, double fallback) const;
};

// @throw io::DataError on ragged rows or an empty table.
CsvTable ParseCsvTable(const std::string& text, const std::string& name);
CsvTable ReadCsvTable(const std::string& path);

}  // namespace ste::internal
