// The record of a run's output files; see include/ste/io/output_record.h.
#include "ste/io/output_record.h"

#include <algorithm>
#include <cctype>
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

// "<name>.tmp.<digits>" -> "<name>"; otherwise empty.
std::string TemporaryOf(const std::string& rel) {
  const size_t at = rel.rfind(".tmp.");
  if (at == std::string::npos || at == 0 || at + 5 == rel.size()) return "";
  for (size_t i = at + 5; i < rel.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(rel[i]))) return "";
  return rel.substr(0, at);
}

// Every non-directory entry under dir, relative to base, except the record
// itself and the subtrees of other runs' output directories.
void ListFiles(const fs::path& base, const fs::path& dir, std::vector<std::string>* out) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    if (it->is_directory(ec) && !it->is_symlink(ec)) {
      if (fs::exists(p / OutputRecord::kFileName, ec)) continue;
      ListFiles(base, p, out);
      continue;
    }
    const std::string rel = p.lexically_relative(base).generic_string();
    if (rel != OutputRecord::kFileName) out->push_back(rel);
  }
}

}  // namespace

OutputRecord::OutputRecord(std::string dir, std::string tool, bool force)
    : dir_(std::move(dir)), tool_(std::move(tool)) {
  const fs::path base = Base(dir_);
  std::error_code ec;
  if (!fs::is_directory(base, ec)) return;
  std::ifstream in(base / kFileName);
  std::string line;
  if (in && std::getline(in, line)) {
    std::istringstream head(line);
    std::string hash, who;
    head >> hash >> who;
    if (hash == "#" && who == tool_)
      while (std::getline(in, line))
        if (!line.empty() && line[0] != '#') earlier_.insert(line);
  }
  std::vector<std::string> present;
  ListFiles(base, base, &present);
  std::sort(present.begin(), present.end());
  for (const std::string& rel : present) {
    if (earlier_.count(rel)) continue;
    const std::string of = TemporaryOf(rel);
    if (!of.empty() && earlier_.count(of)) {
      earlier_.insert(rel);  // an earlier run's unfinished write: removed by Finish()
      continue;
    }
    foreign_.push_back(rel);
  }
  if (!foreign_.empty() && !force) {
    std::string list;
    for (size_t i = 0; i < foreign_.size() && i < 5; ++i) list += (i ? ", " : "") + foreign_[i];
    if (foreign_.size() > 5) list += " and " + std::to_string(foreign_.size() - 5) + " more";
    throw DataError(dir_, 0, 0,
                    "the output directory holds files " + tool_ + " did not write (" + list +
                        "); write elsewhere, or give --force to write there anyway (those files are kept)",
                    kExitCantCreate);
  }
}

void OutputRecord::Add(const std::string& path) {
  const std::string rel = Relative(Base(dir_), path);
  if (rel.empty() || rel == kFileName) return;
  written_.insert(rel);
  std::set<std::string> all = earlier_;
  all.insert(written_.begin(), written_.end());
  Save(all);
}

void OutputRecord::Add(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) Add(p);
}

void OutputRecord::Finish() {
  const fs::path base = Base(dir_);
  std::error_code ec;
  if (written_.empty() || !fs::is_directory(base, ec)) return;
  for (const std::string& rel : earlier_) {
    if (written_.count(rel)) continue;
    const fs::path p = base / rel;
    if (fs::remove(p, ec)) removed_.push_back(rel);
    for (fs::path d = p.parent_path(); d != base && d.lexically_relative(base).native().rfind("..", 0) != 0;
         d = d.parent_path())
      if (!fs::is_directory(d, ec) || !fs::is_empty(d, ec) || !fs::remove(d, ec)) break;
  }
  earlier_.clear();
  Save(written_);
}

void OutputRecord::Save(const std::set<std::string>& files) const {
  std::string text = "# " + tool_ + " outputs: the files its last run wrote here; the next run into this "
                     "directory removes those it does not write again\n";
  for (const std::string& f : files) text += f + "\n";
  WriteFileAtomically((Base(dir_) / kFileName).string(), text);
}

}  // namespace ste::io
