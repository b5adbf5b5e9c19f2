#include "ste/io/atomic_file.h"

#include <unistd.h>

#include <cstdio>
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

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_path_ = path_ + ".tmp." + std::to_string(::getpid());
  {
    std::lock_guard<std::mutex> lock(PendingMutex());
    Pending().insert(tmp_path_);
  }
  out_.open(tmp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw DataError(path_, 0, 0, "cannot create output file", kExitCantCreate);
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
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_path_.c_str());
    throw DataError(path_, 0, 0, "cannot write output file", kExitCantCreate);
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
    throw DataError(dir, 0, 0, "cannot create output directory: " + ec.message(), kExitCantCreate);
}

void RemovePendingTemporaries() {
  std::lock_guard<std::mutex> lock(PendingMutex());
  for (const auto& p : Pending()) std::remove(p.c_str());
}

}  // namespace ste::io
