// WritePlots on a real (tiny) fit: every PNG is written and is a PNG; without
// gnuplot on PATH the result says so and nothing crashes.
#include "ste/plots/fit_plots.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_util.h"

namespace ste::fit {
namespace {

namespace fs = std::filesystem;

class ScopedTempDir {
 public:
  ScopedTempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ste_plots_test.XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data()) ? tmpl : "";
  }
  ~ScopedTempDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

bool StartsWithPngSignature(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {0};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

struct Fixture {
  LoadResult loaded;
  TypeFit fit;
  Posterior post;
};

// One B744 climb, MAP with default options and a short posterior; built once.
const Fixture& B744Fit() {
  static const Fixture* fx = [] {
    auto* f = new Fixture;
    FitRequest req;
    req.inputs = {test::SourcePath("data/examples/B744_7c4779_202007220528_climb.csv")};
    f->loaded = LoadFlights(req);
    const std::vector<TypeGroup> groups = GroupByType(f->loaded);
    EXPECT_EQ(groups.size(), 1u);
    f->fit = FitType(f->loaded, groups.at(0), req);
    mcmc::SamplerOptions so;
    so.chains = 2;
    so.warmup = 50;
    so.draws = 50;
    so.seed = 20240601;
    so.threads = 1;
    so.integrator = mcmc::SamplerOptions::kLeapfrog;
    f->post = SamplePosterior(f->fit.model, f->fit.map, so, {}, nullptr);
    return f;
  }();
  return *fx;
}

bool GnuplotAvailable() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

TEST(WritePlots, WritesEveryPlotAsPng) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const Fixture& fx = B744Fit();
  ScopedTempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const PlotResult r = WritePlots(fx.fit, &fx.post, dir.path());
  EXPECT_EQ(r.error, "");
  for (const char* name : {"trace_density.png", "joint_cd0_k.png", "mass.png", "drag_polar.png", "residuals.png"}) {
    const std::string path = dir.path() + "/" + name;
    ASSERT_TRUE(fs::exists(path)) << path;
    EXPECT_GT(fs::file_size(path), 1000u) << path;
    EXPECT_TRUE(StartsWithPngSignature(path)) << path;
    EXPECT_NE(std::find(r.files.begin(), r.files.end(), path), r.files.end()) << path;
  }
  // Nothing else left behind (no temporaries, no data files).
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    ++entries;
    EXPECT_EQ(e.path().extension(), ".png") << e.path();
  }
  EXPECT_EQ(entries, 5);
}

TEST(WritePlots, MapOnlyWritesPolarResidualsAndMass) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const Fixture& fx = B744Fit();
  ScopedTempDir dir;
  const PlotResult r = WritePlots(fx.fit, nullptr, dir.path());
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.files.size(), 3u);
  for (const char* name : {"drag_polar.png", "residuals.png", "mass.png"})
    EXPECT_TRUE(StartsWithPngSignature(dir.path() + "/" + name)) << name;
  EXPECT_FALSE(fs::exists(dir.path() + "/trace_density.png"));
}

// A whole flight's polar is coloured by phase: each phase its own labelled
// group, the descent reaching lower C_L than the climb (it flies faster and
// higher, lighter); a climb-only fit keeps one unlabelled group per flight.
TEST(WritePlots, AWholeFlightsPolarCloudIsGroupedByPhase) {
  FitRequest req;
  req.inputs = {test::SourcePath("data/recorder/A320_qar2023_full.csv.gz")};
  req.phases = {trajectory::FlightPhase::kClimb, trajectory::FlightPhase::kDescent};
  const LoadResult loaded = LoadFlights(req);
  const std::vector<TypeGroup> groups = GroupByType(loaded);
  ASSERT_EQ(groups.size(), 1u);
  const TypeFit fit = FitType(loaded, groups.at(0), req);
  const std::vector<PolarCloudGroup> cloud = PolarCloudGroups(fit);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud[0].label.rfind("climb, 3,000-10,000 ft: ", 0), 0u) << cloud[0].label;
  EXPECT_EQ(cloud[1].label.rfind("idle descent above 10,000 ft: ", 0), 0u) << cloud[1].label;
  size_t steps = 0;
  for (const PolarCloudGroup& g : cloud) {
    ASSERT_EQ(g.cl.size(), g.cd.size());
    EXPECT_GT(g.cl.size(), 100u);
    EXPECT_NE(g.label.find(std::to_string(g.cl.size()) + " steps"), std::string::npos) << g.label;
    steps += g.cl.size();
  }
  size_t drag_steps = 0;
  for (size_t f = 0; f < fit.model.flights.size(); ++f)
    for (const auto& r : fit.model.Steps(fit.map.x.data(), static_cast<int>(f))) drag_steps += r.has_drag_term;
  EXPECT_EQ(steps, drag_steps);
  EXPECT_LT(*std::min_element(cloud[1].cl.begin(), cloud[1].cl.end()),
            *std::min_element(cloud[0].cl.begin(), cloud[0].cl.end()));
  const std::vector<PolarCloudGroup> one = PolarCloudGroups(B744Fit().fit);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_TRUE(one[0].label.empty());
  if (!GnuplotAvailable()) return;
  ScopedTempDir dir;
  const PlotResult r = WritePlots(fit, nullptr, dir.path());
  EXPECT_EQ(r.error, "");
  EXPECT_TRUE(StartsWithPngSignature(dir.path() + "/drag_polar.png"));
}

TEST(WritePlots, MissingGnuplotIsReportedNotFatal) {
  const Fixture& fx = B744Fit();
  ScopedTempDir dir, empty_bin;
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ASSERT_EQ(::setenv("PATH", empty_bin.path().c_str(), 1), 0);
  const PlotResult r = WritePlots(fx.fit, &fx.post, dir.path());
  if (old)
    ::setenv("PATH", saved.c_str(), 1);
  else
    ::unsetenv("PATH");
  EXPECT_EQ(r.error, "gnuplot not found: install gnuplot-nox (apt-get install gnuplot-nox) to get --plots");
  EXPECT_TRUE(r.files.empty());
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace ste::fit
