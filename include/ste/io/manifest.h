// Input lists: a manifest CSV naming trajectory files, and command-line inputs
// (files, directories, manifests) expanded to one list of trajectory files.
//
//   for (const ste::io::InputFile& f : ste::io::ListInputs({"data/real"}))
//     auto raw = ste::io::ReadTrajectoryCsv(f.path);   // f.typecode from the manifest, if any
//
// A manifest is a CSV whose header has a `file` column (paths relative to the manifest's
// folder) and optionally `typecode`; other columns are ignored. Absolute paths and paths that
// leave the manifest's folder (by "..", or a symbolic link) are refused unless allowed, so that
// a manifest cannot make the tools read any file the user can read.
#pragma once

#include <string>
#include <vector>

#include "ste/io/errors.h"

namespace ste::io {

struct InputFile {
  std::string path;      // resolved path (manifest folder / file), or the argument as given
  std::string typecode;  // from the manifest's typecode column; empty if none
  std::string source;    // manifest path, or empty for a file named directly
  int line = 0;          // 1-based manifest line; 0 for a file named directly
};

// Read a manifest.
// @return one entry per non-blank data row, in manifest order.
// @throw DataError  manifest missing/unreadable (ErrorKind::kNoInput); no `file` column (line 1,
//        column 0, lists the columns found if they look like names); an empty `file` cell, an
//        unterminated quote, or (unless allow_outside_manifest) an absolute path or one leaving
//        the manifest's folder (ErrorKind::kData); a listed file that does not exist or is not a regular
//        file (ErrorKind::kNoInput); each naming the manifest line and column.
std::vector<InputFile> ReadManifest(const std::string& manifest_path, bool allow_outside_manifest = false);

// True if `path` is a readable CSV whose header has a `file` column.
bool IsManifest(const std::string& path);

// Expand command-line inputs: "-" -> standard input (once); a manifest -> its entries; another
// file -> itself; a directory -> its *.csv and *.csv.gz files, sorted by name, where manifests are expanded and CSVs without the
// timestamp and altitude columns (e.g. lookup tables beside the data) are skipped (each skip
// is reported in *notes if given, as are entries that cannot be followed, such as a symbolic
// link loop). The same resolved file is listed once.
// @throw DataError  ErrorKind::kNoInput for an argument that does not exist; manifest errors as above.
std::vector<InputFile> ListInputs(const std::vector<std::string>& args, std::vector<std::string>* notes = nullptr,
                                  bool allow_outside_manifest = false);

}  // namespace ste::io
