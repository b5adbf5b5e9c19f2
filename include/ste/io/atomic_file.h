// Atomic output files: write to "<path>.tmp.<pid>", then rename over <path>,
// so a killed run never leaves a half-written file that looks complete.
//
//   ste::io::AtomicFile f("out/summary.json");
//   f.stream() << text;
//   f.Commit();            // without Commit() the temporary is removed
#pragma once

#include <fstream>
#include <string>

namespace ste::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary if not committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, closes and renames. @throw io::DataError (ErrorKind::kCantCreate) on failure.
  void Commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes `text` to `path` atomically. @throw io::DataError on failure.
void WriteFileAtomically(const std::string& path, const std::string& text);

// Creates a directory and its parents. @throw io::DataError on failure.
void MakeDirectories(const std::string& dir);

// Removes every temporary left by AtomicFile objects still open in this process
// (called from a signal-aware shutdown path).
void RemovePendingTemporaries();

}  // namespace ste::io
