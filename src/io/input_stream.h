// Where a trajectory file's text comes from: standard input for "-", zlib for
// a name ending in .gz, the file itself otherwise. Private to the readers in
// src/io.
//
//   io::InputStream in(path);                 // throws DataError(ErrorKind::kNoInput)
//   ... read in.stream() ...
//   in.ThrowIfCorrupt();                      // a damaged .gz: DataError(ErrorKind::kNoInput)
#pragma once

#include <fstream>
#include <istream>
#include <memory>
#include <string>

#include "ste/io/trajectory_csv.h"

namespace ste::io {

// True for a path ending in ".gz" (any case).
bool IsGzipPath(const std::string& path);

class GzipStreamBuf;

class InputStream {
 public:
  // @throw DataError ErrorKind::kNoInput: the file is missing, a directory, or cannot be opened.
  explicit InputStream(const std::string& path);
  ~InputStream();
  std::istream& stream() { return *stream_; }
  const std::string& name() const { return name_; }
  bool gzip() const { return gzip_ != nullptr; }
  // Reads what is left, so that damage after the point where a reader stopped
  // is found too; then throws if the gzip data were damaged or truncated.
  // @throw DataError ErrorKind::kNoInput naming the file and zlib's reason.
  void ThrowIfCorrupt();

 private:
  std::string name_;
  std::unique_ptr<GzipStreamBuf> gzip_;
  std::unique_ptr<std::ifstream> file_;
  std::unique_ptr<std::istream> gzip_stream_;
  std::istream* stream_ = nullptr;
};

}  // namespace ste::io
