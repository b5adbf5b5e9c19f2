// The engine's entry points for the Python package `ste` (module ste._ste).
// The package's Python layer turns DataFrames into CSV text and the output
// set into pandas and ArviZ objects; this module runs the tools' own library
// calls, so a fit from Python is ste_fit's, option by option.
#include <nanobind/nanobind.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <atomic>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <future>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "ste/aircraft/aircraft_db.h"
#include "ste/build_info.h"
#include "ste/cli/fit_command_line.h"
#include "ste/cli/gap_command_line.h"
#include "ste/cli/sim_command_line.h"
#include "ste/io/errors.h"
#include "ste/physics/atmosphere.h"
#include "ste/physics/thrust.h"
#include "ste/services/fit_run.h"
#include "ste/units.h"

namespace nb = nanobind;
namespace fs = std::filesystem;

namespace {

// A private directory for one run's output set, removed when the run is read.
class ScratchDirectory {
 public:
  ScratchDirectory() {
    std::string pattern = (fs::temp_directory_path() / "ste-python-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw ste::io::DataError(pattern, 0, 0, "cannot create a directory for the run's outputs",
                               ste::io::ErrorKind::kCantCreate);
    path_ = pattern;
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Every file under `root`, as its path relative to `root` and its bytes.
nb::dict ReadTree(const fs::path& root) {
  nb::dict files;
  if (!fs::exists(root)) return files;
  std::vector<fs::path> paths;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file()) paths.push_back(entry.path());
  std::sort(paths.begin(), paths.end());
  for (const fs::path& p : paths) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    const std::string bytes = text.str();
    files[nb::str(fs::relative(p, root).generic_string().c_str())] = nb::bytes(bytes.data(), bytes.size());
  }
  return files;
}

const char* KindName(ste::io::ErrorKind kind) { return ste::io::ErrorKindName(kind); }

// The result of a run that was refused at its command line: its exit code and message.
nb::dict Refused(int exit_code, std::string message, const char* tool) {
  nb::dict result;
  result["exit_code"] = exit_code;
  result["out"] = exit_code == 0 ? message : "";
  result["err"] = exit_code == 0 ? "" : message;
  result["files"] = nb::dict();
  result["interrupted"] = false;
  const std::string prefix = std::string(tool) + ": ";
  if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
  while (!message.empty() && message.back() == '\n') message.pop_back();
  // The parse's failures are options (64), their values (78) or a calibration file (65, 66).
  const int c = exit_code;
  nb::dict failure;
  failure["kind"] = c == 0 ? "none" : c == 78 ? "config" : c == 65 ? "data" : c == 66 ? "no_input" : "usage";
  failure["file"] = "";
  failure["line"] = 0;
  failure["column"] = 0;
  failure["message"] = message;
  result["failure"] = failure;
  return result;
}

// Runs `body(out, err)` on a thread of its own while this one, without the
// GIL, waits and checks for Ctrl-C every 0.1 s: an interrupt sets *stop (the
// run ends as SIGINT ends the tool, what exists kept and marked interrupted)
// and is reported in the result, not raised here. The output set in `out_dir`
// is read into the result as {relative path: bytes}.
nb::dict RunInThread(const std::function<int(std::ostream&, std::ostream&)>& body, std::atomic<bool>* stop,
                     const std::string& out_dir, const ste::services::RunFailure& failure) {
  std::ostringstream out, err;
  bool interrupted = false;
  std::packaged_task<int()> task([&] { return body(out, err); });
  std::future<int> done = task.get_future();
  std::thread worker;
  {
    nb::gil_scoped_release no_gil;
    worker = std::thread(std::move(task));
  }
  while (true) {
    bool finished;
    {
      nb::gil_scoped_release no_gil;
      finished = done.wait_for(std::chrono::milliseconds(100)) == std::future_status::ready;
    }
    if (finished) break;
    if (PyErr_CheckSignals() != 0) {  // KeyboardInterrupt (or another signal's exception): stop, then report
      PyErr_Clear();
      interrupted = true;
      if (stop) stop->store(true);
    }
  }
  {
    nb::gil_scoped_release no_gil;
    worker.join();
  }
  const int code = done.get();
  nb::dict result;
  result["exit_code"] = code;
  result["out"] = out.str();
  result["err"] = err.str();
  result["files"] = ReadTree(out_dir);
  result["interrupted"] = interrupted;
  if (code != 0 && failure.kind != ste::io::ErrorKind::kNone) {
    nb::dict f;
    f["kind"] = KindName(failure.kind);
    f["file"] = failure.file;
    f["line"] = failure.line;
    f["column"] = failure.column;
    f["message"] = failure.message;
    result["failure"] = f;
  } else {
    result["failure"] = nb::none();
  }
  return result;
}

// A Python callable as a C++ callback: called with the GIL held; an exception
// it raises is reported as unraisable (the run goes on). The run copies its
// callbacks on its own threads, so the callable is held through a shared
// pointer (a copy touches no Python reference count) and released with the GIL.
template <typename... Args>
std::function<void(Args...)> PythonCallback(nb::object callable, const char* where) {
  if (callable.is_none()) return {};
  std::shared_ptr<nb::object> held(new nb::object(std::move(callable)), [](nb::object* o) {
    nb::gil_scoped_acquire gil;
    delete o;
  });
  return [held, where](Args... args) {
    nb::gil_scoped_acquire gil;
    try {
      (*held)(args...);
    } catch (nb::python_error& e) {
      e.discard_as_unraisable(where);
    }
  };
}

using Texts = std::vector<std::tuple<std::string, std::string, std::string>>;

// The output set is the result's (save(dir) writes it), so a run is never given --out.
void RefuseOut(const std::vector<std::string>& args) {
  for (const std::string& a : args)
    if (a == "--out" || a.rfind("--out=", 0) == 0)
      throw std::invalid_argument("--out is not an option here: the result's save(dir) writes the set");
}

// ste_fit with `args` (its options, without the program's name and --out) on
// the files they name and on `texts` (name, CSV text, typecode) in memory.
// `progress(label, fraction, finished)`.
nb::dict RunFit(const std::vector<std::string>& args, const Texts& texts, nb::object progress) {
  RefuseOut(args);
  ste::cli::FitCommandLine parsed = ste::cli::ParseFitCommandLine(args, !texts.empty());
  if (parsed.exit_code >= 0) return Refused(parsed.exit_code, parsed.message, "ste_fit");
  ste::services::FitRun& run = parsed.run;
  for (const auto& [name, text, typecode] : texts) run.req.texts.push_back({name, text, typecode});
  ScratchDirectory scratch;
  run.out_dir = (scratch.path() / "out").string();
  run.progress_bars = ste::io::ProgressMode::kOff;
  std::atomic<bool> stop{false};
  run.stop = &stop;
  ste::services::RunFailure failure;
  run.failure = &failure;
  run.progress = PythonCallback<const std::string&, double, bool>(progress, "ste.fit progress callback");
  return RunInThread([&run](std::ostream& out, std::ostream& err) { return ste::services::RunFit(run, out, err); },
                     &stop, run.out_dir, failure);
}

// ste_gap with `args` (without --out) on the files they name and on `texts`.
// `progress(message)` is told each stage.
nb::dict RunGap(std::vector<std::string> args, const Texts& texts, nb::object progress) {
  ScratchDirectory scratch;
  const std::string out_dir = (scratch.path() / "out").string();
  RefuseOut(args);
  args.insert(args.begin(), {"--out", out_dir});
  ste::cli::GapCommandLine parsed = ste::cli::ParseGapCommandLine(args, !texts.empty());
  if (parsed.exit_code >= 0) return Refused(parsed.exit_code, parsed.message, "ste_gap");
  ste::services::GapRun& run = parsed.run;
  for (const auto& [name, text, typecode] : texts) run.req.texts.push_back({name, text, typecode});
  ste::services::RunFailure failure;
  run.failure = &failure;
  run.go.progress = PythonCallback<const std::string&>(progress, "ste.gap progress callback");
  return RunInThread(
      [&run](std::ostream& out, std::ostream& err) { return ste::services::RunGap(std::move(run), out, err); }, nullptr,
      out_dir, failure);
}

// ste_sim with `args` (without --out).
nb::dict RunSim(std::vector<std::string> args) {
  ScratchDirectory scratch;
  const std::string out_dir = (scratch.path() / "out").string();
  RefuseOut(args);
  args.insert(args.begin(), {"--out", out_dir});
  ste::cli::SimCommandLine parsed = ste::cli::ParseSimCommandLine(args);
  if (parsed.exit_code >= 0) return Refused(parsed.exit_code, parsed.message, "ste_sim");
  ste::services::SimRun& run = parsed.run;
  ste::services::RunFailure failure;
  run.failure = &failure;
  return RunInThread([&run](std::ostream& out, std::ostream& err) { return ste::services::RunSim(run, out, err); },
                     nullptr, out_dir, failure);
}

// One type of the built-in tables (with `engine`: "default", "max-thrust" or a name of data/engines.csv).
nb::dict Aircraft(const std::string& typecode, const std::string& engine) {
  const auto& db = ste::aircraft::AircraftDatabase::Builtin();
  ste::aircraft::EngineChoice choice;
  const ste::aircraft::AircraftSpec a = ste::aircraft::FromString(engine, &choice) ? db.Find(typecode, choice)
                                                                                  : db.FindWithEngine(typecode, engine);
  nb::dict d;
  d["typecode"] = a.typecode;
  d["name"] = a.name;
  d["wing_area_m2"] = a.wing_area_m2;
  d["wing_span_m"] = a.wing_span_m;
  d["aspect_ratio"] = a.aspect_ratio;
  d["mtow_kg"] = a.mtow_kg;
  d["oew_kg"] = a.oew_kg;
  d["mlw_kg"] = a.mlw_kg;
  d["max_fuel_kg"] = a.max_fuel_kg;
  d["n_engines"] = a.n_engines;
  d["cruise_height_m"] = a.cruise_height_m;
  d["cruise_mach"] = a.cruise_mach;
  d["mmo"] = a.mmo;
  d["vmo_kt"] = a.vmo_kt;
  d["flap_type"] = a.flap_type;
  d["openap_cd0"] = a.openap_cd0;
  d["openap_k"] = a.openap_k;
  d["openap_e"] = a.openap_e;
  d["engine"] = a.engine.name;
  d["engine_max_thrust_N"] = a.engine.max_thrust_N;
  d["engine_bpr"] = a.engine.bpr;
  const auto prior = a.mass_prior();
  d["mass_prior_lower_kg"] = prior.lower_kg;
  d["mass_prior_upper_kg"] = prior.upper_kg;
  return d;
}

// The maximum-climb thrust of all engines [N] (Bartel & Young as OpenAP evaluates it, exact form) at
// each (TAS [kt], pressure altitude [ft], vertical rate [ft/min]), ISA + dT: in the units of a
// trajectory file, converted by the engine's own factors (units.h) as its reader converts them.
// `atmosphere` "isa" is the engine's; "openap" OpenAP 2.6.2's (physics::OpenapAtmosphere), to compare with its numbers.
std::vector<double> ClimbThrust(const std::string& typecode, const std::string& engine, const std::vector<double>& tas_kt,
                                const std::vector<double>& h_ft, const std::vector<double>& roc_fpm, double dT_K,
                                const std::string& atmosphere) {
  if (atmosphere != "isa" && atmosphere != "openap")
    throw std::invalid_argument("atmosphere '" + atmosphere + "': expected isa or openap");
  if (tas_kt.size() != h_ft.size() || tas_kt.size() != roc_fpm.size())
    throw std::invalid_argument("tas, altitude and vertical rate must have the same length");
  const auto& db = ste::aircraft::AircraftDatabase::Builtin();
  ste::aircraft::EngineChoice choice;
  const ste::aircraft::AircraftSpec a = ste::aircraft::FromString(engine, &choice) ? db.Find(typecode, choice)
                                                                                  : db.FindWithEngine(typecode, engine);
  const ste::physics::TurbofanThrust thrust = a.MakeThrust(ste::physics::ThrustForm::kExact);
  using namespace ste::units;
  std::vector<double> out(tas_kt.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const double v = tas_kt[i] * kKnot_mps, h = h_ft[i] * kFoot_m, roc = roc_fpm[i] * kFootPerMinute_mps;
    out[i] = atmosphere == "isa" ? thrust.Climb(v, h, roc, dT_K)
                                 : thrust.Climb<ste::physics::OpenapAtmosphere>(v, h, roc, dT_K);
  }
  return out;
}

}  // namespace

NB_MODULE(_ste, m) {
  m.doc() = "The STE drag-polar engine's C++ entry points (use the package ste).";
  m.def("version", [] { return std::string(ste::BuildInfo().version); }, "The engine library's version.");
  m.def("version_text", [] { return ste::VersionText("ste"); }, "Version, commit and build options.");
  m.def("run_fit", &RunFit, nb::arg("args"), nb::arg("texts"), nb::arg("progress").none() = nb::none(),
        "Runs ste_fit with these options on the files named and the CSV texts given; returns the exit code, "
        "the printed text, the output set as {relative path: bytes} and the failure.");
  m.def("run_gap", &RunGap, nb::arg("args"), nb::arg("texts"), nb::arg("progress").none() = nb::none(),
        "Runs ste_gap with these options (without --out); returns as run_fit.");
  m.def("run_sim", &RunSim, nb::arg("args"), "Runs ste_sim with these options (without --out); returns as run_fit.");
  m.def("aircraft", &Aircraft, nb::arg("typecode"), nb::arg("engine") = "default",
        "One aircraft type of the built-in tables.");
  m.def("climb_thrust", &ClimbThrust, nb::arg("typecode"), nb::arg("engine"), nb::arg("tas_kt"), nb::arg("h_ft"),
        nb::arg("roc_fpm"), nb::arg("dT_K") = 0.0, nb::arg("atmosphere") = "isa",
        "Maximum-climb thrust of all engines [N].");
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const ste::aircraft::UnknownAircraftError& e) {
      PyErr_SetString(PyExc_LookupError, e.what());
    }
  });
}
