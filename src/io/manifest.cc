// Manifest and input-list expansion.
#include "internal/text.h"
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
  reader.set_max_bytes(kMaxLineBytes);  // only the header line is wanted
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

std::string Quoted(const std::string& s) { return "'" + internal::ShortPrefix(s, 200) + "'"; }

// Where a manifest's `file` cell points, refused when it is absolute or leaves the manifest's
// folder (through "..", or a symbolic link) unless allow_outside: a manifest from elsewhere
// must not make the tool read, and quote from, any file the user can read.
fs::path ResolveListed(const std::string& manifest_path, const fs::path& folder, const std::string& cell, int line,
                       int column, bool allow_outside) {
  const fs::path listed(cell);
  const fs::path p = listed.is_absolute() ? listed : folder / listed;
  if (allow_outside) return p;
  const std::string hint = " (paths in a manifest are relative to its folder; --allow-outside-manifest allows others)";
  if (listed.is_absolute())
    throw DataError(manifest_path, line, column, "absolute path " + Quoted(cell) + " refused" + hint);
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(folder.empty() ? fs::path(".") : folder, ec);
  const fs::path target = fs::weakly_canonical(p, ec);
  const fs::path rel = target.lexically_relative(base);
  if (ec || rel.empty() || *rel.begin() == "..")
    throw DataError(manifest_path, line, column, "path " + Quoted(cell) + " leaves the manifest's folder" + hint);
  return p;
}

}  // namespace

bool IsManifest(const std::string& path) {
  // Manifests are plain CSV; standard input and .gz files are trajectories.
  if (path == kStdinArgument || IsGzipPath(path)) return false;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  return HasColumn(ReadHeader(path), "file");
}

std::vector<InputFile> ReadManifest(const std::string& manifest_path, bool allow_outside_manifest) {
  std::error_code ec;
  if (!fs::is_regular_file(manifest_path, ec))
    throw DataError(manifest_path, 0, 0, "manifest not found or not a file", ErrorKind::kNoInput);
  std::ifstream in(manifest_path, std::ios::binary);
  if (!in) throw DataError(manifest_path, 0, 0, "cannot open manifest", ErrorKind::kNoInput);
  CsvRecordReader reader(in, ',');
  reader.set_max_bytes(kDefaultMaxFileBytes);
  std::string first;
  if (!reader.PeekFirstLine(&first)) throw DataError(manifest_path, 0, 0, "empty manifest (no header line)");
  reader.set_delimiter(DetectDelimiter(first));
  std::vector<std::string> header;
  reader.Next(&header);
  int file_col = -1, type_col = -1;
  std::string found;
  for (size_t i = 0; i < header.size(); ++i) {
    header[i] = Trim(header[i]);
    const std::string h = Lower(header[i]);
    if (h == "file" && file_col < 0) file_col = static_cast<int>(i);
    if (h == "typecode" && type_col < 0) type_col = static_cast<int>(i);
    found += (i ? ", " : "") + header[i];
  }
  if (file_col < 0)
    throw DataError(manifest_path, 1, 0,
                    "manifest has no 'file' column; " +
                        (LooksLikeColumnNames(header) ? "columns found: " + internal::ShortPrefix(found, 300)
                                                      : std::string("the first line does not look like column names")));

  const fs::path folder = fs::path(manifest_path).parent_path();
  std::vector<InputFile> out;
  std::vector<std::string> row;
  while (reader.Next(&row)) {
    const int line = reader.line();
    bool blank = true;
    for (const auto& f : row)
      if (!Trim(f).empty()) { blank = false; break; }
    if (blank) continue;
    if (reader.unterminated_quote() || reader.quoted_field_too_long() || reader.line_too_long())
      throw DataError(manifest_path, line, 0, "unterminated or over-long quoted field, or an over-long line");
    const std::string file = static_cast<int>(row.size()) > file_col ? Trim(row[file_col]) : "";
    if (file.empty()) throw DataError(manifest_path, line, file_col + 1, "empty 'file' cell");
    const fs::path p = ResolveListed(manifest_path, folder, file, line, file_col + 1, allow_outside_manifest);
    if (!fs::exists(p, ec))
      throw DataError(manifest_path, line, file_col + 1, "listed file " + Quoted(p.string()) + " does not exist",
                      ErrorKind::kNoInput);
    if (!fs::is_regular_file(p, ec))
      throw DataError(manifest_path, line, file_col + 1, "listed file " + Quoted(p.string()) + " is not a regular file",
                      ErrorKind::kNoInput);
    InputFile f;
    f.path = p.lexically_normal().string();
    if (type_col >= 0 && static_cast<int>(row.size()) > type_col) f.typecode = Trim(row[type_col]);
    f.source = manifest_path;
    f.line = line;
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<InputFile> ListInputs(const std::vector<std::string>& args, std::vector<std::string>* notes,
                                  bool allow_outside_manifest) {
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
      // Entries that cannot be followed (a symbolic link loop, a dangling link) are noted and
      // skipped; the listing itself never follows links into subdirectories.
      for (fs::directory_iterator it(arg, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code entry_ec;
        const bool regular = it->is_regular_file(entry_ec);
        const bool csv = IsCsvName(it->path());
        if (entry_ec) {
          if (csv && notes) notes->push_back(it->path().string() + ": skipped (" + entry_ec.message() + ")");
          continue;
        }
        if (regular && csv) csvs.push_back(it->path());
      }
      if (ec && notes) notes->push_back(arg + ": listing stopped (" + ec.message() + ")");
      std::sort(csvs.begin(), csvs.end());
      // Manifests first so that their typecodes win over a bare listing of the same file.
      std::vector<fs::path> plain;
      for (const auto& p : csvs) {
        const auto header = ReadHeader(p.string());
        if (HasColumn(header, "file") && IsManifest(p.string())) {
          for (auto& f : ReadManifest(p.string(), allow_outside_manifest)) add(std::move(f));
        } else if (HasColumn(header, "timestamp") && HasColumn(header, "altitude")) {
          plain.push_back(p);
        } else if (notes) {
          notes->push_back(p.string() + ": skipped (neither a trajectory nor a manifest)");
        }
      }
      for (const auto& p : plain) add(InputFile{p.string(), "", "", 0});
    } else if (fs::exists(arg, ec)) {
      if (IsManifest(arg)) {
        for (auto& f : ReadManifest(arg, allow_outside_manifest)) add(std::move(f));
      } else {
        add(InputFile{arg, "", "", 0});
      }
    } else if (ec && ec != std::errc::no_such_file_or_directory) {
      throw DataError(arg, 0, 0, "cannot be read (" + ec.message() + ")", ErrorKind::kNoInput);
    } else {
      throw DataError(arg, 0, 0, "no such file or directory", ErrorKind::kNoInput);
    }
  }
  return out;
}

}  // namespace ste::io
