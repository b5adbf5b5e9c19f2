// Drawing PNGs with gnuplot (an optional run-time tool, Debian package
// gnuplot-nox), shared by the plots of ste_fit and ste_gap: finding the tool,
// quoting text for its scripts, a private temporary directory for data files,
// and a session that runs one script per PNG, checks the PNG signature and
// renames it into place (a failed plot never leaves a half-written image).
//
//   internal::PlotResult result;
//   internal::Gnuplot gp;
//   if (!gp.Open(dir, &result)) return result;   // result.error says why (e.g. no gnuplot)
//   const std::string data = gp.Data("x.dat", "1 2\n");
//   gp.Run("x.png", 900, 600, "plot " + internal::GpString(data) + " with lines");
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace ste::internal {

struct PlotResult {
  std::vector<std::string> files;  // PNGs written, full paths, in the order drawn
  std::string error;               // empty if every plot was drawn; else what failed (first failure and a count)
};

// printf of one number.
std::string Fmt(const char* fmt, double v);
// A shell word: '...' with embedded quotes as '\''.
std::string ShellQuote(const std::string& s);
// A gnuplot double-quoted string literal: backslash, quote and newline escaped.
std::string GpString(const std::string& s);
// Text from the data (type names, file names) made literal for enhanced text mode.
std::string EnhancedLiteral(const std::string& s);
// A qualitative palette of 12 colours, cycled.
const char* Colour(int i);
constexpr int kNumColours = 12;

// The executable `name` on PATH, or "" if there is none.
std::string FindOnPath(const std::string& name);
// Whether the file starts with the 8-byte PNG signature.
bool IsPng(const std::string& path);

// One plotting session into an output directory.
class Gnuplot {
 public:
  Gnuplot();
  ~Gnuplot();
  Gnuplot(const Gnuplot&) = delete;
  Gnuplot& operator=(const Gnuplot&) = delete;

  // Finds gnuplot, creates `dir` and a private temporary directory. On failure
  // sets result->error ("gnuplot not found: install gnuplot-nox ...") and
  // returns false. `result` collects the files and failures of later Run calls.
  bool Open(const std::string& dir, PlotResult* result);
  // Writes a data file into the temporary directory; returns its path for the script.
  std::string Data(const std::string& name, const std::string& text) const;
  // Runs `body` (everything after terminal and output) and moves the PNG into place.
  void Run(const std::string& png_name, int width, int height, const std::string& body);
  // Whether the terminal is pngcairo (transparency, antialiasing) rather than png.
  bool cairo() const;
  // Records a failure that is not a gnuplot run.
  void Fail(const std::string& what);
  // Appends "(and N more plots failed)" to the error when more than one failed.
  void Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ste::internal
