// Stan CSV output has the layout of data/reference/stan_csv_template_chain1.csv
// (the file cmdstanpy 1.3.2 and ArviZ 0.23.4 were checked to accept) and round-trips.
#include "ste/mcmc/stan_csv.h"

#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mcmc_test_targets.h"

namespace ste::mcmc {
namespace {

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(f, line)) lines.push_back(line);
  return lines;
}

std::string Key(const std::string& comment) {
  const size_t eq = comment.find('=');
  if (comment.empty() || comment[0] != '#' || eq == std::string::npos) return "";
  std::string key = comment.substr(1, eq - 1);
  key.erase(0, key.find_first_not_of(' '));
  key.erase(key.find_last_not_of(' ') + 1);
  return key;
}

// Index of the first line equal to / starting with `prefix`, or -1.
int Find(const std::vector<std::string>& lines, const std::string& prefix, int from = 0) {
  for (int i = from; i < static_cast<int>(lines.size()); ++i) {
    if (lines[i].rfind(prefix, 0) == 0) return i;
  }
  return -1;
}

int CountDunder(const std::string& header) {
  int n = 0;
  size_t start = 0;
  while (start <= header.size()) {
    size_t end = header.find(',', start);
    if (end == std::string::npos) end = header.size();
    const std::string col = header.substr(start, end - start);
    if (col.size() >= 2 && col.compare(col.size() - 2, 2, "__") == 0) ++n;
    start = end + 1;
  }
  return n;
}

class Named : public testing::Gaussian {
 public:
  using Gaussian::Gaussian;
  std::vector<std::string> ParameterNames() const override { return {"cd0", "m[1]", "m[2]"}; }
};

SampleResult SmallRun(SamplerOptions::Metric metric, SamplerOptions::Algorithm algorithm) {
  Eigen::MatrixXd cov(3, 3);
  cov << 1, 0.3, 0, 0.3, 1, 0, 0, 0, 4;
  Named target(Eigen::VectorXd::Zero(3), cov);
  SamplerOptions o;
  o.chains = 2;
  o.warmup = 30;
  o.draws = 25;
  o.seed = 12345;
  o.metric = metric;
  o.algorithm = algorithm;
  o.integrator = SamplerOptions::kLeapfrog;
  return RunChains(target, Eigen::VectorXd::Zero(3), o, nullptr, nullptr);
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + name;
}

void CheckLayoutAgainstTemplate(const std::string& path, bool hmc, bool dense, int num_samples) {
  const std::vector<std::string> tmpl = Lines(testing::ReferencePath("stan_csv_template_chain1.csv"));
  const std::vector<std::string> ours = Lines(path);
  ASSERT_FALSE(tmpl.empty());
  const int tmpl_header = Find(tmpl, "lp__");
  const int header = Find(ours, "lp__");
  ASSERT_GT(tmpl_header, 0);
  ASSERT_GT(header, 0);
  // Every "# key = value" comment key of the template (before its header) is present, in the same order.
  std::vector<std::string> tmpl_keys, our_keys;
  for (int i = 0; i < tmpl_header; ++i) {
    const std::string key = Key(tmpl[i]);
    // engine is optional (README) and left out for Metropolis output.
    if (!key.empty() && (hmc || key != "engine")) tmpl_keys.push_back(key);
  }
  for (int i = 0; i < header; ++i) {
    ASSERT_EQ(ours[i][0], '#') << "line " << i + 1;
    if (!Key(ours[i]).empty()) our_keys.push_back(Key(ours[i]));
  }
  size_t k = 0;
  for (const std::string& key : our_keys) {
    if (k < tmpl_keys.size() && key == tmpl_keys[k]) ++k;
  }
  EXPECT_EQ(k, tmpl_keys.size()) << "missing or reordered key: " << (k < tmpl_keys.size() ? tmpl_keys[k] : "");
  // Required values.
  EXPECT_GE(Find(ours, "# method = sample"), 0);
  EXPECT_GE(Find(ours, "#     algorithm = hmc"), 0);
  EXPECT_EQ(Find(ours, "#         engine = nuts") >= 0, hmc);
  EXPECT_GE(Find(ours, "#     num_samples = " + std::to_string(num_samples)), 0);
  EXPECT_GE(Find(ours, dense ? "#         metric = dense_e" : "#         metric = diag_e"), 0);
  // Header: lp__ first and the 7 HMC __ columns in the template's order.
  const std::string tmpl_stats = "lp__,accept_stat__,stepsize__,treedepth__,n_leapfrog__,divergent__,energy__,";
  if (hmc) {
    EXPECT_EQ(ours[header].rfind(tmpl_stats, 0), 0u) << ours[header];
    EXPECT_EQ(CountDunder(ours[header]), 7);
    EXPECT_EQ(tmpl[tmpl_header].rfind(tmpl_stats, 0), 0u);
  } else {
    EXPECT_LT(CountDunder(ours[header]), 7);
  }
  EXPECT_NE(ours[header].find(",m.1,m.2"), std::string::npos) << ours[header];
  int row = header + 1;
  if (hmc) {
    // Adaptation block right after the header, as in the template.
    EXPECT_EQ(ours[row], tmpl[tmpl_header + 1]);  // "# Adaptation terminated"
    EXPECT_EQ(ours[row + 1].rfind("# Step size = ", 0), 0u);
    EXPECT_EQ(tmpl[tmpl_header + 2].rfind("# Step size = ", 0), 0u);
    if (dense) {
      EXPECT_EQ(ours[row + 2], "# Elements of inverse mass matrix:");
      row += 3 + 3;
    } else {
      EXPECT_EQ(ours[row + 2], tmpl[tmpl_header + 3]);  // "# Diagonal elements of inverse mass matrix:"
      row += 4;
    }
  } else {
    EXPECT_EQ(Find(ours, "# Adaptation terminated"), -1);
  }
  // Draw rows.
  int rows = 0;
  while (row < static_cast<int>(ours.size()) && ours[row][0] != '#') {
    ++rows;
    ++row;
  }
  EXPECT_EQ(rows, num_samples);
  // Timing block: same shape as the template's last five lines.
  ASSERT_EQ(static_cast<int>(ours.size()) - row, 5);
  const int t = static_cast<int>(tmpl.size()) - 5;
  EXPECT_EQ(ours[row], tmpl[t]);  // "#"
  EXPECT_EQ(ours[row + 1].rfind("#  Elapsed Time: ", 0), 0u);
  EXPECT_EQ(tmpl[t + 1].rfind("#  Elapsed Time: ", 0), 0u);
  for (int i = 1; i <= 3; ++i) {
    const std::string suffix = tmpl[t + i].substr(tmpl[t + i].find(" seconds"));
    EXPECT_EQ(ours[row + i].substr(ours[row + i].find(" seconds")), suffix);
    EXPECT_EQ(ours[row + i].find(" seconds") > 16, true);
  }
  EXPECT_EQ(ours[row + 4], "#");
}

void ExpectRoundTrip(const StanCsvChain& written, const StanCsvChain& read) {
  EXPECT_EQ(read.column_names, written.column_names);
  ASSERT_EQ(read.values.rows(), written.values.rows());
  EXPECT_TRUE(read.values == written.values);  // bit-identical doubles
  EXPECT_EQ(read.num_samples, written.num_samples);
  EXPECT_EQ(read.num_warmup, written.num_warmup);
  EXPECT_EQ(read.seed, written.seed);
  EXPECT_EQ(read.id, written.id);
  EXPECT_EQ(read.metric, written.metric);
  EXPECT_EQ(read.model, written.model);
  EXPECT_EQ(read.has_adaptation, written.has_adaptation);
  if (written.has_adaptation) {
    EXPECT_EQ(read.step_size, written.step_size);
    if (written.metric == "dense_e") {
      EXPECT_TRUE(read.inv_metric_dense == written.inv_metric_dense);
    } else {
      EXPECT_TRUE(read.inv_metric_diag == written.inv_metric_diag);
    }
  }
  EXPECT_NEAR(read.warmup_seconds, written.warmup_seconds, 1e-6);  // written with 6 decimals
  EXPECT_NEAR(read.sampling_seconds, written.sampling_seconds, 1e-6);
}

TEST(StanCsv, DiagNutsMatchesTemplateAndRoundTrips) {
  const SampleResult r = SmallRun(SamplerOptions::kDiag, SamplerOptions::kNuts);
  const StanCsvChain csv = MakeStanCsvChain(r, 1, "ste_test");
  EXPECT_EQ(csv.id, 2);
  EXPECT_EQ(csv.column_names.back(), "m.2");
  const std::string path = TempPath("ste_test_diag_2.csv");
  WriteStanCsv(path, csv);
  CheckLayoutAgainstTemplate(path, /*hmc=*/true, /*dense=*/false, 25);
  ExpectRoundTrip(csv, ReadStanCsv(path));
  // No temporary file is left behind.
  EXPECT_FALSE(std::ifstream(path + ".tmp.0").good());
  std::remove(path.c_str());
}

TEST(StanCsv, DenseNutsWritesTheFullInverseMetric) {
  const SampleResult r = SmallRun(SamplerOptions::kDense, SamplerOptions::kNuts);
  const StanCsvChain csv = MakeStanCsvChain(r, 0, "ste_test");
  ASSERT_EQ(csv.inv_metric_dense.rows(), 3);
  const std::string path = TempPath("ste_test_dense_1.csv");
  WriteStanCsv(path, csv);
  CheckLayoutAgainstTemplate(path, true, true, 25);
  ExpectRoundTrip(csv, ReadStanCsv(path));
  std::remove(path.c_str());
}

TEST(StanCsv, MetropolisIsFixedParamLayout) {
  const SampleResult r = SmallRun(SamplerOptions::kDiag, SamplerOptions::kMetropolis);
  const StanCsvChain csv = MakeStanCsvChain(r, 0, "ste_test");
  EXPECT_FALSE(csv.has_adaptation);
  const std::string path = TempPath("ste_test_rwm_1.csv");
  WriteStanCsv(path, csv);
  CheckLayoutAgainstTemplate(path, false, false, 25);
  ExpectRoundTrip(csv, ReadStanCsv(path));
  std::remove(path.c_str());
}

// cmdstanpy 2 reads a CSV only with CmdStan's config JSON beside it: the
// nested layout {"method": {"value": "sample", "sample": {...}}}, the CSV's own
// name as output file, one chain per JSON with its id, and num_samples equal to
// the rows of the CSV.
TEST(StanCsv, ConfigJsonBesideEachCsvDescribesItsChain) {
  EXPECT_EQ(StanConfigPath("out/draws_3.csv"), "out/draws_3_config.json");
  EXPECT_EQ(StanConfigPath("out.d/draws"), "out.d/draws_config.json");
  const SampleResult r = SmallRun(SamplerOptions::kDiag, SamplerOptions::kNuts);
  StanCsvChain csv = MakeStanCsvChain(r, 1, "ste_test");
  const std::string path = TempPath("ste_cfg_draws_2.csv");
  const std::vector<std::string> written = WriteStanCsvWithConfig(path, csv);
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[0], path);
  EXPECT_EQ(written[1], TempPath("ste_cfg_draws_2_config.json"));
  std::ifstream in(written[1]);
  ASSERT_TRUE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* k : {"stan_major_version", "stan_minor_version", "stan_patch_version"})
    EXPECT_TRUE(j.at(k).is_string()) << k;
  EXPECT_EQ(j.at("model_name"), "ste_test");
  EXPECT_EQ(j.at("id"), 2);
  EXPECT_EQ(j.at("output").at("file"), "ste_cfg_draws_2.csv");
  const nlohmann::json& m = j.at("method");
  EXPECT_EQ(m.at("value"), "sample");
  const nlohmann::json& s = m.at("sample");
  EXPECT_EQ(s.at("num_samples"), r.chains[1].draws.rows());
  EXPECT_EQ(s.at("num_warmup"), 30);
  EXPECT_EQ(s.at("num_chains"), 1);
  EXPECT_EQ(s.at("save_warmup"), false);
  EXPECT_EQ(s.at("algorithm").at("value"), "hmc");
  EXPECT_EQ(s.at("algorithm").at("hmc").at("engine").at("value"), "nuts");
  EXPECT_EQ(s.at("algorithm").at("hmc").at("engine").at("nuts").at("max_depth"), 10);
  EXPECT_EQ(s.at("algorithm").at("hmc").at("metric").at("value"), "diag_e");
  // The CSV names itself as its output file too.
  const StanCsvChain back = ReadStanCsv(path);
  EXPECT_EQ(back.output_file, "ste_cfg_draws_2.csv");
  EXPECT_EQ(back.num_samples, s.at("num_samples").get<int>());
  // Metropolis output has no HMC statistics: cmdstanpy reads it as fixed_param.
  const SampleResult rw = SmallRun(SamplerOptions::kDiag, SamplerOptions::kMetropolis);
  const nlohmann::json jr = nlohmann::json::parse(StanConfigJson(MakeStanCsvChain(rw, 0, "ste_test"), "d_1.csv"));
  EXPECT_EQ(jr.at("method").at("sample").at("algorithm").at("value"), "fixed_param");
  for (const auto& f : written) std::remove(f.c_str());
}

TEST(StanCsv, ReadsTheTemplate) {
  const StanCsvChain t = ReadStanCsv(testing::ReferencePath("stan_csv_template_chain1.csv"));
  EXPECT_EQ(t.model, "ste_b744");
  EXPECT_EQ(t.num_samples, 10);
  EXPECT_EQ(t.values.rows(), 10);
  EXPECT_EQ(t.column_names.size(), 13u);
  EXPECT_EQ(t.step_size, 0.412);
  EXPECT_EQ(t.inv_metric_diag.size(), 5);
  EXPECT_EQ(t.values(0, 0), -1235.49);
  EXPECT_EQ(t.values(9, 12), 284030.0);
  EXPECT_EQ(t.seed, 12345u);
  EXPECT_DOUBLE_EQ(t.warmup_seconds, 0.12);
  EXPECT_DOUBLE_EQ(t.sampling_seconds, 0.10);
}

TEST(StanCsv, ErrorsNameFileAndLine) {
  const std::string path = TempPath("ste_bad.csv");
  {
    std::ofstream f(path);
    f << "# model = x\nlp__,a\n1,2\n3,oops\n";
  }
  try {
    ReadStanCsv(path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ":4:2"), std::string::npos) << what;
  }
  std::remove(path.c_str());
  EXPECT_THROW(ReadStanCsv(TempPath("does_not_exist.csv")), std::runtime_error);
  StanCsvChain bad;
  bad.column_names = {"x"};
  EXPECT_THROW(WriteStanCsv(path, bad), std::invalid_argument);
  EXPECT_EQ(StanColumnName("m[1,2]"), "m.1.2");
  EXPECT_EQ(StanColumnName("cd0"), "cd0");
}

}  // namespace
}  // namespace ste::mcmc
