// The tools' runs as library calls: a simulated set written by RunSim, fitted
// by RunFit and diagnosed by RunGap, each returning the tools' exit codes and
// writing the tools' files, with their text on the streams given.
#include <gtest/gtest.h>

#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "ste/io/errors.h"
#include "ste/services/exit_codes.h"
#include "ste/services/fit_run.h"
#include "ste/services/gap_run.h"
#include "ste/model/effect_registry.h"
#include "ste/services/sim_run.h"

namespace ste::services {
namespace {

namespace fs = std::filesystem;

class ServicesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "ste_services_test.XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(ServicesTest, SimulateThenFitThenDiagnose) {
  SimRun sim;
  sim.type = "A320";
  sim.fo.n_flights = 2;
  sim.fo.seed = 3;
  sim.out_dir = dir_ + "/sim";
  std::ostringstream out, err;
  ASSERT_EQ(RunSim(sim, out, err), kExitOk) << err.str();
  EXPECT_NE(out.str().find("wrote 2 A320 flights"), std::string::npos) << out.str();
  for (const char* f : {"manifest.csv", "truth.json", "A320_sim3_0.csv", "A320_sim3_1.csv"})
    EXPECT_TRUE(fs::exists(sim.out_dir + "/" + f)) << f;

  FitRun fit;
  fit.req.inputs = {sim.out_dir + "/manifest.csv"};
  fit.manifest = sim.out_dir + "/manifest.csv";
  fit.req.sample = false;
  fit.out_dir = dir_ + "/fit";
  out.str(""), err.str("");
  ASSERT_EQ(RunFit(fit, out, err), kExitOk) << err.str();
  EXPECT_NE(out.str().find("C_D0 = "), std::string::npos) << out.str();
  for (const char* f : {"summary.json", "steps.csv", "drag_polar_table.csv"})
    EXPECT_TRUE(fs::exists(fit.out_dir + "/" + f)) << f;

  GapRun gap;
  gap.inputs = {sim.out_dir + "/manifest.csv"};
  gap.out_dir = dir_ + "/gap";
  gap.quiet = true;
  gap.go.candidates = {model::effects::Bank()};
  out.str(""), err.str("");
  ASSERT_EQ(RunGap(gap, out, err), kExitOk) << err.str();
  EXPECT_EQ(out.str(), "");  // quiet
  EXPECT_TRUE(fs::exists(gap.out_dir + "/gap.json"));
  EXPECT_TRUE(fs::exists(gap.out_dir + "/report.md"));
}

TEST_F(ServicesTest, BadRequestsGiveTheToolsExitCodesAndNoOutput) {
  SimRun sim;
  sim.type = "X999";
  sim.out_dir = dir_ + "/sim";
  std::ostringstream out, err;
  EXPECT_EQ(RunSim(sim, out, err), kExitConfig);
  EXPECT_NE(err.str().find("unknown aircraft type 'X999'"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(sim.out_dir + "/truth.json"));

  FitRun fit;
  fit.req.inputs = {dir_ + "/missing.csv"};
  fit.out_dir = dir_ + "/fit";
  err.str("");
  EXPECT_NE(RunFit(fit, out, err), kExitOk);
  EXPECT_NE(err.str().find("missing.csv"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(fit.out_dir + "/summary.json"));

  GapRun gap;
  gap.out_dir = dir_ + "/gap";
  err.str("");
  EXPECT_EQ(RunGap(gap, out, err), kExitUsage);  // no inputs
  EXPECT_NE(err.str().find("no input files"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace ste::services
