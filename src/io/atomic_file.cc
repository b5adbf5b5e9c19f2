#include "ste/io/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>

#include "ste/io/errors.h"

namespace ste::io {
namespace {

std::mutex& PendingMutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& Pending() {
  static std::set<std::string> s;
  return s;
}

std::string Cause(int err) { return err ? std::string(": ") + std::strerror(err) : std::string(); }

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_path_ = path_ + ".tmp." + std::to_string(::getpid());
  {
    std::lock_guard<std::mutex> lock(PendingMutex());
    Pending().insert(tmp_path_);
  }
  errno = 0;
  out_.open(tmp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw DataError(path_, 0, 0, "cannot create output file" + Cause(errno), ErrorKind::kCantCreate);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(tmp_path_.c_str());
  }
  std::lock_guard<std::mutex> lock(PendingMutex());
  Pending().erase(tmp_path_);
}

void AtomicFile::Commit() {
  // A write error (a full disk) may surface at any write, the flush or the
  // close: errno is taken at the first failure seen.
  int err = out_ ? 0 : errno;
  if (!err) errno = 0;
  out_.flush();
  if (!out_ && !err) err = errno;
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!out_ && !err) err = errno;
  if (!ok || !out_) {
    std::remove(tmp_path_.c_str());
    throw DataError(path_, 0, 0, "cannot write output file" + Cause(err), ErrorKind::kCantCreate);
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    err = errno;
    std::remove(tmp_path_.c_str());
    throw DataError(path_, 0, 0, "cannot write output file" + Cause(err), ErrorKind::kCantCreate);
  }
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.stream() << text;
  f.Commit();
}

void MakeDirectories(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw DataError(dir, 0, 0, "cannot create output directory: " + ec.message(), ErrorKind::kCantCreate);
}

void RemovePendingTemporaries() {
  std::lock_guard<std::mutex> lock(PendingMutex());
  for (const auto& p : Pending()) std::remove(p.c_str());
}

}  // namespace ste::io
