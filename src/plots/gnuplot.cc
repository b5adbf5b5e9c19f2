#include "ste/plots/gnuplot.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ste/io/atomic_file.h"

namespace ste::internal {
namespace {

namespace fs = std::filesystem;

const char* const kColours[kNumColours] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                                           "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939"};

// "pngcairo" if this gnuplot has it, else "png".
std::string DetectTerminal(const std::string& gnuplot) {
  const std::string cmd = ShellQuote(gnuplot) + " -e 'set terminal' 2>&1 </dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return "png";
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out.find("pngcairo") != std::string::npos ? "pngcairo" : "png";
}

}  // namespace

std::string Fmt(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// "\n" in titles breaks the line and "\\_" reaches enhanced text as "\_".
std::string GpString(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') q += '\\';
    if (c == '\n') {
      q += "\\n";
      continue;
    }
    q += c;
  }
  return q + "\"";
}

std::string EnhancedLiteral(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::strchr("_^{}@&~\\", c)) out += '\\';
    out += c;
  }
  return out;
}

const char* Colour(int i) { return kColours[((i % kNumColours) + kNumColours) % kNumColours]; }

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

bool IsPng(const std::string& path) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::ifstream in(path, std::ios::binary);
  unsigned char got[8] = {0};
  in.read(reinterpret_cast<char*>(got), 8);
  return in.gcount() == 8 && std::memcmp(got, kSig, 8) == 0;
}

struct Gnuplot::Impl {
  std::string gnuplot, terminal, out_dir, tmp;  // tmp: private temporary directory ("" if none)
  PlotResult* result = nullptr;
  int failures = 0;
  ~Impl() {
    if (tmp.empty()) return;
    std::error_code ec;
    fs::remove_all(tmp, ec);
  }
};

Gnuplot::Gnuplot() : impl_(std::make_unique<Impl>()) {}
Gnuplot::~Gnuplot() = default;

bool Gnuplot::Open(const std::string& dir, PlotResult* result) {
  impl_->result = result;
  impl_->out_dir = dir;
  impl_->gnuplot = FindOnPath("gnuplot");
  if (impl_->gnuplot.empty()) {
    result->error = "gnuplot not found: install gnuplot-nox (apt-get install gnuplot-nox) to get --plots";
    return false;
  }
  try {
    io::MakeDirectories(dir);
  } catch (const std::exception& e) {
    result->error = std::string("plots: ") + e.what();
    return false;
  }
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base && *base ? base : "/tmp") + "/ste_plots.XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data())) {
    result->error = std::string("plots: cannot create a temporary directory: ") + std::strerror(errno);
    return false;
  }
  impl_->tmp = buf.data();
  impl_->terminal = DetectTerminal(impl_->gnuplot);
  return true;
}

std::string Gnuplot::Data(const std::string& name, const std::string& text) const {
  const std::string path = impl_->tmp + "/" + name;
  std::ofstream(path) << text;
  return path;
}

bool Gnuplot::cairo() const { return impl_->terminal == "pngcairo"; }

void Gnuplot::Fail(const std::string& what) {
  if (impl_->result->error.empty()) impl_->result->error = what;
  ++impl_->failures;
}

void Gnuplot::Finish() {
  if (impl_->failures > 1)
    impl_->result->error += " (and " + std::to_string(impl_->failures - 1) + " more plots failed)";
}

void Gnuplot::Run(const std::string& png_name, int width, int height, const std::string& body) {
  const std::string final_path = impl_->out_dir + "/" + png_name;
  const std::string tmp_png = final_path + ".tmp." + std::to_string(::getpid());
  std::ostringstream s;
  if (impl_->terminal == "pngcairo")
    s << "set terminal pngcairo enhanced size " << width << "," << height << " font 'Sans,13' linewidth 1.3\n";
  else
    s << "set terminal png enhanced size " << width << "," << height << "\n";
  s << "set output " << GpString(tmp_png) << "\n"
    << "set encoding utf8\nset grid lc rgb '#dddddd' lw 1\nset border lw 1.2\n"
    << body << "\nunset output\n";
  const std::string script = Data(png_name + ".gp", s.str());
  const std::string err = impl_->tmp + "/" + png_name + ".err";
  const std::string cmd = ShellQuote(impl_->gnuplot) + " " + ShellQuote(script) + " >/dev/null 2>" +
                          ShellQuote(err) + " </dev/null";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0 || !IsPng(tmp_png) || fs::file_size(tmp_png, ec) == 0) {
    std::ifstream in(err);
    std::string msg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    if (msg.size() > 600) msg = "..." + msg.substr(msg.size() - 600);
    fs::remove(tmp_png, ec);
    Fail(png_name + ": gnuplot failed (exit status " + std::to_string(rc) + ")" + (msg.empty() ? "" : ": " + msg));
    return;
  }
  fs::rename(tmp_png, final_path, ec);
  if (ec) {
    fs::remove(tmp_png, ec);
    Fail(png_name + ": cannot rename into " + final_path);
    return;
  }
  impl_->result->files.push_back(final_path);
}

}  // namespace ste::internal
