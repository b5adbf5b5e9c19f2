#include "io/input_stream.h"

#include <zlib.h>

#include <filesystem>
#include <iostream>
#include <vector>

#include "internal/text.h"
#include "ste/io/errors.h"

namespace ste::io {

// A read-only stream buffer over zlib's gzread. A decompression error ends the
// stream and is kept in error(): the CSV reader sees the end of its input and
// InputStream::ThrowIfCorrupt turns the error into a message naming the file.
class GzipStreamBuf : public std::streambuf {
 public:
  explicit GzipStreamBuf(const std::string& path) : path_(path), buffer_(1 << 16) { file_ = gzopen(path.c_str(), "rb"); }
  ~GzipStreamBuf() override {
    if (file_) gzclose(file_);
  }
  bool is_open() const { return file_ != nullptr; }
  const std::string& error() const { return error_; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    if (!file_ || !error_.empty()) return traits_type::eof();
    const int n = gzread(file_, buffer_.data(), static_cast<unsigned>(buffer_.size()));
    if (first_read_) {
      first_read_ = false;
      // gzread passes data without a gzip header through unchanged; a .gz that is
      // not gzip data is named as such rather than read as text.
      if (gzdirect(file_)) {
        error_ = n > 0 ? "not gzip-compressed data (no gzip header)" : "empty file (no gzip header)";
        return traits_type::eof();
      }
    }
    int errnum = Z_OK;
    const char* msg = gzerror(file_, &errnum);
    if (n < 0 || (errnum != Z_OK && errnum != Z_STREAM_END)) {
      std::string reason = msg && *msg ? msg : "error";
      // zlib puts the path in front of its message; the DataError names the file already.
      if (reason.rfind(path_ + ": ", 0) == 0) reason.erase(0, path_.size() + 2);
      error_ = "damaged or truncated gzip data (zlib: " + reason + ")";
      return traits_type::eof();
    }
    if (n == 0) return traits_type::eof();
    setg(buffer_.data(), buffer_.data(), buffer_.data() + n);
    return traits_type::to_int_type(*gptr());
  }

 private:
  std::string path_;
  gzFile file_ = nullptr;
  std::vector<char> buffer_;
  std::string error_;
  bool first_read_ = true;
};

std::string InputName(const std::string& path) { return path == kStdinArgument ? kStdinName : path; }

bool IsGzipPath(const std::string& path) {
  const std::string l = internal::Lower(path);
  return l.size() > 3 && l.compare(l.size() - 3, 3, ".gz") == 0;
}

InputStream::InputStream(const std::string& path) : name_(InputName(path)) {
  if (path == kStdinArgument) {
    stream_ = &std::cin;
    return;
  }
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw DataError(path, 0, 0, "no such file", ErrorKind::kNoInput);
  if (std::filesystem::is_directory(path, ec))
    throw DataError(path, 0, 0, "is a directory, not a CSV file", ErrorKind::kNoInput);
  if (IsGzipPath(path)) {
    gzip_ = std::make_unique<GzipStreamBuf>(path);
    if (!gzip_->is_open())
      throw DataError(path, 0, 0, "cannot open file (permission denied or unreadable)", ErrorKind::kNoInput);
    gzip_stream_ = std::make_unique<std::istream>(gzip_.get());
    stream_ = gzip_stream_.get();
    return;
  }
  file_ = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file_) throw DataError(path, 0, 0, "cannot open file (permission denied or unreadable)", ErrorKind::kNoInput);
  stream_ = file_.get();
}

InputStream::~InputStream() = default;

void InputStream::ThrowIfCorrupt() {
  if (!gzip_) return;
  if (gzip_->error().empty()) {
    stream_->clear();
    char sink[1 << 14];
    while (stream_->read(sink, sizeof sink) || stream_->gcount() > 0) {
    }
  }
  if (!gzip_->error().empty()) throw DataError(name_, 0, 0, gzip_->error(), ErrorKind::kNoInput);
}

}  // namespace ste::io
