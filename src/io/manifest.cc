// Manifest and input-list expansion.
#include "ste/internal/text.h"
#include "ste/io/manifest.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include "io/input_stream.h"
#include "ste/io/trajectory_csv.h"

namespace ste::io {
namespace fs = std::filesystem;
namespace {

using internal::Trim;
using internal::Lower;

// Header fields of a CSV file (empty if it cannot be read).
std::vector<std::string> ReadHeader(const std::string& path) {
  std::unique_ptr<InputStream> source;
  try {
    source = std::make_unique<InputStream>(path);
  } catch (const DataError&) {
    return {};
  }
  std::istream& in = source->stream();
  CsvRecordReader reader(in, ',');
  std::string first;
  if (!reader.PeekFirstLine(&first)) return {};
  reader.set_delimiter(DetectDelimiter(first));
  std::vector<std::string> header;
  reader.Next(&header);
  for (auto& h : header) h = Lower(Trim(h));
  return header;
}

bool HasColumn(const std::vector<std::string>& header, const std::string& name) {
  return std::find(header.begin(), header.end(), name) != header.end();
}

std::string Key(const std::string& path) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(path, ec);
  return ec ? path : c.string();
}

// Trajectory files in a directory: *.csv and gzip-compressed *.csv.gz.
bool IsCsvName(const fs::path& p) {
  const std::string name = Lower(p.filename().string());
  auto ends = [&](const std::string& suffix) {
    return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return ends(".csv") || ends(".csv.gz");
}

}  // namespace

bool IsManifest(const std::string& path) {
  // Manifests are plain CSV; standard input and .gz files are trajectories.
  if (path == kStdinArgument || IsGzipPath(path)) return false;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  return HasColumn(ReadHeader(path), "file");
}

std::vector<InputFile> ReadManifest(const std::string& manifest_path) {
  std::error_code ec;
  if (!fs::is_regular_file(manifest_path, ec))
    throw DataError(manifest_path, 0, 0, "manifest not found or not a file", kExitNoInput);
  std::ifstream in(manifest_path, std::ios::binary);
  if (!in) throw DataError(manifest_path, 0, 0, "cannot open manifest", kExitNoInput);
  CsvRecordReader reader(in, ',');
  std::string first;
  if (!reader.PeekFirstLine(&first)) throw DataError(manifest_path, 0, 0, "empty manifest (no header line)");
  reader.set_delimiter(DetectDelimiter(first));
  std::vector<std::string> header;
  reader.Next(&header);
  int file_col = -1, type_col = -1;
  std::string found;
  for (size_t i = 0; i < header.size(); ++i) {
    const std::string h = Lower(Trim(header[i]));
    if (h == "file" && file_col < 0) file_col = static_cast<int>(i);
    if (h == "typecode" && type_col < 0) type_col = static_cast<int>(i);
    found += (i ? ", " : "") + Trim(header[i]);
  }
  if (file_col < 0) throw DataError(manifest_path, 1, 0, "manifest has no 'file' column; columns found: " + found);

  const fs::path folder = fs::path(manifest_path).parent_path();
  std::vector<InputFile> out;
  std::vector<std::string> row;
  while (reader.Next(&row)) {
    const int line = reader.line();
    bool blank = true;
    for (const auto& f : row)
      if (!Trim(f).empty()) { blank = false; break; }
    if (blank) continue;
    const std::string file = static_cast<int>(row.size()) > file_col ? Trim(row[file_col]) : "";
    if (file.empty()) throw DataError(manifest_path, line, file_col + 1, "empty 'file' cell");
    const fs::path p = fs::path(file).is_absolute() ? fs::path(file) : folder / file;
    if (!fs::is_regular_file(p, ec))
      throw DataError(manifest_path, line, file_col + 1, "listed file '" + p.string() + "' does not exist",
                      kExitNoInput);
    InputFile f;
    f.path = p.lexically_normal().string();
    if (type_col >= 0 && static_cast<int>(row.size()) > type_col) f.typecode = Trim(row[type_col]);
    f.source = manifest_path;
    f.line = line;
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<InputFile> ListInputs(const std::vector<std::string>& args, std::vector<std::string>* notes) {
  std::vector<InputFile> out;
  std::set<std::string> seen;
  auto add = [&](InputFile f) {
    if (seen.insert(Key(f.path)).second) out.push_back(std::move(f));
  };
  for (const auto& arg : args) {
    std::error_code ec;
    if (arg == kStdinArgument) {  // standard input: one trajectory, read once
      add(InputFile{arg, "", "", 0});
    } else if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> csvs;
      for (const auto& e : fs::directory_iterator(arg, ec)) {
        if (!e.is_regular_file()) continue;
        if (IsCsvName(e.path())) csvs.push_back(e.path());
      }
      std::sort(csvs.begin(), csvs.end());
      // Manifests first so that their typecodes win over a bare listing of the same file.
      std::vector<fs::path> plain;
      for (const auto& p : csvs) {
        const auto header = ReadHeader(p.string());
        if (HasColumn(header, "file") && IsManifest(p.string())) {
          for (auto& f : ReadManifest(p.string())) add(std::move(f));
        } else if (HasColumn(header, "timestamp") && HasColumn(header, "altitude")) {
          plain.push_back(p);
        } else if (notes) {
          notes->push_back(p.string() + ": skipped (neither a trajectory nor a manifest)");
        }
      }
      for (const auto& p : plain) add(InputFile{p.string(), "", "", 0});
    } else if (fs::exists(arg, ec)) {
      if (IsManifest(arg)) {
        for (auto& f : ReadManifest(arg)) add(std::move(f));
      } else {
        add(InputFile{arg, "", "", 0});
      }
    } else {
      throw DataError(arg, 0, 0, "no such file or directory", kExitNoInput);
    }
  }
  return out;
}

}  // namespace ste::io
