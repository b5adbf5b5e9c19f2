// What a run wrote into its output directory, listed in DIR/.ste_outputs, so
// that the next run into the same directory leaves no stale file behind (a
// 2-chain run after a 4-chain one must not leave draws_3.csv and draws_4.csv),
// and so that a directory holding files no run of the tool wrote is not mixed
// with its outputs unless asked to.
//
//   io::OutputRecord record("fit", "ste_fit", /*force=*/false);  // throws on foreign files
//   io::WriteFileAtomically("fit/summary.json", text);
//   record.Add("fit/summary.json");
//   record.Finish();  // removes the earlier run's files this run did not write
//
// The record on disk lists the earlier run's files and this run's until
// Finish(), so a run that stops half-way still leaves every file known to the
// next one. Files named "<recorded>.tmp.<n>" (what a killed run's atomic writes
// leave) count as the earlier run's. A subdirectory that holds its own
// .ste_outputs is another run's output directory: it is neither checked nor
// touched.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace ste::io {

class OutputRecord {
 public:
  static constexpr const char* kFileName = ".ste_outputs";

  // Reads dir's record (if any) and checks what dir holds. Nothing is written
  // until Add(). A record written by another tool counts as no record.
  // @param dir    output directory; need not exist.
  // @param tool   the writing tool's name, e.g. "ste_fit".
  // @param force  accept files in dir that are not in the record (they are kept).
  // @throw DataError (kExitCantCreate) naming dir and some of the files, if dir
  //        holds files that are not the earlier run's and force is false.
  OutputRecord(std::string dir, std::string tool, bool force);

  // Records a file this run wrote; a path outside dir is ignored.
  // @throw DataError (kExitCantCreate) if the record cannot be written.
  void Add(const std::string& path);
  void Add(const std::vector<std::string>& paths);

  // Removes the earlier run's files that this run did not write (and the
  // directories they leave empty), then keeps only this run's files in the
  // record. A run that wrote nothing (every type failed) leaves all as it was.
  // @throw DataError (kExitCantCreate) if the record cannot be written.
  void Finish();

  // Files in dir that no run of the tool wrote, kept because of force.
  const std::vector<std::string>& foreign() const { return foreign_; }
  // The earlier run's files Finish() removed, relative to dir.
  const std::vector<std::string>& removed() const { return removed_; }

 private:
  void Save(const std::set<std::string>& files) const;
  std::string dir_, tool_;
  std::set<std::string> earlier_, written_;  // relative to dir_
  std::vector<std::string> foreign_, removed_;
};

}  // namespace ste::io
