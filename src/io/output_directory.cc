// A run's output directory; see include/ste/io/output_directory.h.
#include "ste/io/output_directory.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ste/io/atomic_file.h"
#include "ste/io/errors.h"

namespace ste::io {
namespace {

namespace fs = std::filesystem;

fs::path Base(const std::string& dir) {
  fs::path b = fs::absolute(dir.empty() ? "." : dir).lexically_normal();
  if (!b.has_filename() && b.has_parent_path()) b = b.parent_path();  // "out/" -> "out"
  return b;
}

// `path` relative to `base`, in generic form; empty if it lies outside.
std::string Relative(const fs::path& base, const std::string& path) {
  const fs::path r = fs::absolute(path).lexically_normal().lexically_relative(base);
  if (r.empty() || r == "." || *r.begin() == "..") return "";
  return r.generic_string();
}

bool IsStagingName(const fs::path& p) {
  return p.filename().string().rfind(OutputDirectory::kStagingPrefix, 0) == 0;
}

// "<name>.tmp.<digits>" -> "<name>"; otherwise empty. Earlier versions wrote
// their temporaries beside the outputs; a killed run of one may have left them.
std::string TemporaryOf(const std::string& rel) {
  const size_t at = rel.rfind(".tmp.");
  if (at == std::string::npos || at == 0 || at + 5 == rel.size()) return "";
  for (size_t i = at + 5; i < rel.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(rel[i]))) return "";
  return rel.substr(0, at);
}

// Every non-directory entry under dir, relative to base, except the record,
// staging directories and the subtrees of other runs' output directories.
void ListFiles(const fs::path& base, const fs::path& dir, std::vector<std::string>* out) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    if (IsStagingName(p)) continue;
    if (it->is_directory(ec) && !it->is_symlink(ec)) {
      if (fs::exists(p / OutputDirectory::kRecordName, ec)) continue;
      ListFiles(base, p, out);
      continue;
    }
    const std::string rel = p.lexically_relative(base).generic_string();
    if (rel != OutputDirectory::kRecordName) out->push_back(rel);
  }
}

[[noreturn]] void CantCreate(const std::string& path, const std::string& what) {
  throw DataError(path, 0, 0, what, ErrorKind::kCantCreate);
}

// Removes `p` and the directories it leaves empty, up to (not including) base.
void RemoveWithEmptyParents(const fs::path& base, const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
  for (fs::path d = p.parent_path(); d != base && d.lexically_relative(base).native().rfind("..", 0) != 0;
       d = d.parent_path())
    if (!fs::is_directory(d, ec) || !fs::is_empty(d, ec) || !fs::remove(d, ec)) break;
}

}  // namespace

OutputDirectory::OutputDirectory(std::string dir, std::string tool, bool force)
    : dir_(std::move(dir)), tool_(std::move(tool)) {
  const fs::path base = Base(dir_);
  base_ = base.string();
  const std::string shown = dir_.empty() ? "." : dir_;
  std::error_code ec;
  if (!fs::exists(base, ec)) {
    fs::create_directories(base, ec);
    if (ec) CantCreate(shown, "cannot create output directory: " + ec.message());
    created_dir_ = true;
  }
  if (!fs::is_directory(base, ec)) CantCreate(shown, "the output path exists and is not a directory");
  // The lock: on the directory itself, so no lock file is left behind, and
  // released by the kernel when the process ends, however it ends.
  lock_fd_ = ::open(base_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd_ < 0) CantCreate(shown, std::string("cannot open output directory: ") + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (err == EWOULDBLOCK)
      CantCreate(shown, "another run is writing into this output directory; wait for it to finish or choose "
                        "another --out (two runs never mix their outputs)");
    CantCreate(shown, std::string("cannot lock output directory: ") + std::strerror(err));
  }
  // Holding the lock, any staging directory here is a killed run's.
  for (fs::directory_iterator it(base, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code rm;
    if (IsStagingName(it->path())) fs::remove_all(it->path(), rm);
  }

  std::ifstream in(base / kRecordName);
  std::string line;
  if (in && std::getline(in, line)) {
    std::istringstream head(line);
    std::string hash, who;
    head >> hash >> who;
    if (hash == "#" && who == tool_)
      while (std::getline(in, line))
        if (!line.empty() && line[0] != '#') earlier_.push_back(line);
  }
  std::sort(earlier_.begin(), earlier_.end());
  auto is_earlier = [this](const std::string& rel) {
    return std::binary_search(earlier_.begin(), earlier_.end(), rel);
  };
  std::vector<std::string> present, leftovers;
  ListFiles(base, base, &present);
  std::sort(present.begin(), present.end());
  for (const std::string& rel : present) {
    if (is_earlier(rel)) continue;
    const std::string of = TemporaryOf(rel);
    if (!of.empty() && is_earlier(of)) {
      leftovers.push_back(rel);  // an unfinished write of an earlier run: removed by Commit()
      continue;
    }
    foreign_.push_back(rel);
  }
  if (!foreign_.empty() && !force) {
    std::string list;
    for (size_t i = 0; i < foreign_.size() && i < 5; ++i) list += (i ? ", " : "") + foreign_[i];
    if (foreign_.size() > 5) list += " and " + std::to_string(foreign_.size() - 5) + " more";
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (created_dir_) fs::remove(base, ec);
    CantCreate(shown, "the output directory holds files " + tool_ + " did not write (" + list +
                          "); write elsewhere, or give --force to write there anyway (those files are kept)");
  }
  earlier_.insert(earlier_.end(), leftovers.begin(), leftovers.end());
  std::sort(earlier_.begin(), earlier_.end());

  staging_ = (base / (std::string(kStagingPrefix) + std::to_string(::getpid()))).string();
  fs::create_directory(staging_, ec);
  if (ec) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    CantCreate(shown, "cannot create a staging directory in the output directory: " + ec.message());
  }
}

OutputDirectory::~OutputDirectory() {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  if (!committed_ && created_dir_ && fs::is_empty(base_, ec)) fs::remove(base_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

std::string OutputDirectory::Path(const std::string& final_path) const {
  if (Relative(base_, final_path).empty()) return final_path;  // outside dir
  const fs::path p = fs::absolute(final_path);
  return (fs::path(Directory(p.parent_path().string())) / p.filename()).string();
}

std::string OutputDirectory::Directory(const std::string& final_dir) const {
  fs::path staged;
  if (Base(final_dir) == fs::path(base_)) {
    staged = staging_;
  } else {
    const std::string rel = Relative(base_, final_dir);
    if (rel.empty()) return final_dir;  // outside dir
    staged = fs::path(staging_) / rel;
  }
  std::error_code ec;
  fs::create_directories(staged, ec);
  if (ec) CantCreate(final_dir, "cannot create output directory: " + ec.message());
  return staged.string();
}

std::string OutputDirectory::FinalPath(const std::string& staged_path) const {
  const std::string rel = Relative(staging_, staged_path);
  if (rel.empty()) return staged_path;
  return (fs::path(dir_.empty() ? "." : dir_) / rel).lexically_normal().string();
}

std::string OutputDirectory::Shown(const std::string& text) const {
  if (staging_.empty()) return text;
  const std::string from = staging_ + "/";
  const std::string to = dir_.empty() ? "./" : dir_.back() == '/' ? dir_ : dir_ + "/";
  std::string out = text;
  for (size_t at = out.find(from); at != std::string::npos; at = out.find(from, at + to.size()))
    out.replace(at, from.size(), to);
  return out;
}

void OutputDirectory::Commit() {
  const fs::path base(base_), staging(staging_);
  std::vector<std::string> written;
  ListFiles(staging, staging, &written);
  // An atomic write still open would leave "<file>.tmp.<pid>": not an output.
  written.erase(std::remove_if(written.begin(), written.end(),
                               [](const std::string& r) { return !TemporaryOf(r).empty(); }),
                written.end());
  std::sort(written.begin(), written.end());
  if (written.empty()) return;  // nothing staged: dir stays as it was (removed again if this run made it)
  committed_ = true;
  // The record first lists both runs' files, so that a stop during the
  // renames still leaves every file known to the next run.
  std::vector<std::string> both = earlier_;
  both.insert(both.end(), written.begin(), written.end());
  std::sort(both.begin(), both.end());
  both.erase(std::unique(both.begin(), both.end()), both.end());
  SaveRecord(both);
  for (const std::string& rel : written) {
    const fs::path to = base / rel;
    std::error_code ec;
    fs::create_directories(to.parent_path(), ec);
    if (ec) CantCreate((fs::path(dir_) / rel).parent_path().string(), "cannot create output directory: " + ec.message());
    if (std::rename((staging / rel).c_str(), to.c_str()) != 0)
      CantCreate((fs::path(dir_.empty() ? "." : dir_) / rel).string(),
                 std::string("cannot move the output into place: ") + std::strerror(errno));
  }
  for (const std::string& rel : earlier_) {
    if (std::binary_search(written.begin(), written.end(), rel)) continue;
    std::error_code ec;
    if (fs::exists(base / rel, ec)) removed_.push_back(rel);
    RemoveWithEmptyParents(base, base / rel);
  }
  earlier_ = written;
  SaveRecord(written);
}

void OutputDirectory::SaveRecord(const std::vector<std::string>& files) const {
  std::string text = "# " + tool_ + " outputs: the files its last run wrote here; the next run into this "
                     "directory removes those it does not write again\n";
  for (const std::string& f : files) text += f + "\n";
  WriteFileAtomically((fs::path(base_) / kRecordName).string(), text);
}

}  // namespace ste::io
