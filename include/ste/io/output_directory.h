// A run's output directory (--out): its outputs appear whole or not at all,
// one run writes into it at a time, and no stale file of an earlier run stays.
//
//   io::OutputDirectory out("fit", "ste_fit", /*force=*/false);  // locks fit/, checks it
//   io::WriteFileAtomically(out.Path("fit/summary.json"), text);  // written into the staging directory
//   out.Commit();  // moves the set into fit/ and removes the earlier run's files not written again
//
// - Whole or nothing. Files are written into a staging directory inside DIR
//   (DIR/.ste_staging.<pid>) and moved into place by Commit(), renames only,
//   after the record is saved. A run that fails before Commit() (a write
//   error, a full disk, an internal error, a kill) leaves DIR's earlier
//   contents as they were; the destructor removes the staging directory, and
//   a killed run's is removed by the next run into DIR.
// - One run at a time. The constructor takes an exclusive lock on DIR
//   (flock(2) on the directory, released when the process ends, however it
//   ends); a second run into the same DIR is refused at once (exit 73).
// - No stale files. DIR/.ste_outputs lists the files the last run wrote, so
//   a 2-chain run after a 4-chain one leaves no draws_3.csv. A directory
//   holding files no run of the tool wrote is refused unless forced (they are
//   then kept). A subdirectory holding its own .ste_outputs is another run's
//   output directory: neither checked nor touched.
#pragma once

#include <string>
#include <vector>

namespace ste::io {

class OutputDirectory {
 public:
  static constexpr const char* kRecordName = ".ste_outputs";
  static constexpr const char* kStagingPrefix = ".ste_staging.";

  // Creates dir if missing, locks it, removes a killed run's staging
  // directory, checks what dir holds and creates this run's staging directory.
  // @param dir    output directory ("" is the working directory).
  // @param tool   the writing tool's name, e.g. "ste_fit".
  // @param force  accept files in dir that are not in the record (they are kept).
  // @throw DataError (ErrorKind::kCantCreate) naming dir: it cannot be created or
  //        locked, another run holds it, or it holds files that are not the
  //        earlier run's and force is false.
  OutputDirectory(std::string dir, std::string tool, bool force);
  // Without Commit(): removes the staging directory (and dir itself if this
  // run created it and it is empty). Never throws.
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  // Where to write the file that will be `final_path`: its place in the
  // staging directory (parent directories created). A path outside dir is
  // returned unchanged (written directly; not part of the set).
  // @throw DataError (ErrorKind::kCantCreate) if a parent directory cannot be created.
  std::string Path(const std::string& final_path) const;
  // The same for a directory that will be `final_dir` (created).
  std::string Directory(const std::string& final_dir) const;
  // The final path of a staged file (for messages); other paths unchanged.
  std::string FinalPath(const std::string& staged_path) const;
  // `text` (an error message) with every staged path shown as its final path.
  std::string Shown(const std::string& text) const;

  // Moves every file of the staging directory into dir (their subdirectories
  // created), removes the earlier run's files that were not written again
  // (and the directories they leave empty) and saves the record. A run that
  // staged nothing (every type failed) leaves dir as it was.
  // @throw DataError (ErrorKind::kCantCreate) naming the path and the cause.
  void Commit();

  const std::string& dir() const { return dir_; }
  // Files in dir that no run of the tool wrote, kept because of force.
  const std::vector<std::string>& foreign() const { return foreign_; }
  // The earlier run's files Commit() removed, relative to dir.
  const std::vector<std::string>& removed() const { return removed_; }

 private:
  void SaveRecord(const std::vector<std::string>& files) const;
  std::string dir_, tool_, base_, staging_;  // base_ and staging_ absolute
  std::vector<std::string> earlier_;         // the earlier run's files, relative to dir, sorted
  std::vector<std::string> foreign_, removed_;
  int lock_fd_ = -1;
  bool created_dir_ = false, committed_ = false;
};

}  // namespace ste::io
