// Diagnostics against the ArviZ 0.23.4 oracle (data/reference, see README_mcmc.md).
#include "ste/diagnostics/diagnostics.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mcmc_test_targets.h"

namespace ste::diagnostics {
namespace {

using ste::mcmc::testing::ReferencePath;
using ste::mcmc::testing::RelDiff;

constexpr double kRelTol = 1e-6;

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

Csv ReadCsv(const std::string& path) {
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << "cannot open " << path;
  Csv csv;
  std::string line;
  bool first = true;
  while (std::getline(f, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (first) {
      csv.header = fields;
      first = false;
    } else {
      csv.rows.push_back(fields);
    }
  }
  return csv;
}

// Series name -> draws x chains.
std::map<std::string, Eigen::MatrixXd> LoadChains() {
  const Csv csv = ReadCsv(ReferencePath("mcmc_diag_chains.csv"));
  int max_chain = 0, max_draw = 0;
  for (const auto& r : csv.rows) {
    max_chain = std::max(max_chain, std::stoi(r[0]));
    max_draw = std::max(max_draw, std::stoi(r[1]));
  }
  std::map<std::string, Eigen::MatrixXd> out;
  for (size_t j = 2; j < csv.header.size(); ++j) out[csv.header[j]] = Eigen::MatrixXd::Constant(max_draw, max_chain, NAN);
  for (const auto& r : csv.rows) {
    const int c = std::stoi(r[0]) - 1, d = std::stoi(r[1]) - 1;
    for (size_t j = 2; j < csv.header.size(); ++j) out[csv.header[j]](d, c) = std::stod(r[j]);
  }
  return out;
}

// Against the chi-square table (Abramowitz & Stegun 26.4): upper 5 %, 1 % and
// 0.1 % points.
TEST(ChiSquareQuantile, TableValues) {
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 3.841459, 1e-5);   // exact branch
  EXPECT_NEAR(ChiSquareQuantile(0.99, 2), 9.210340, 1e-5);   // exact branch
  EXPECT_NEAR(ChiSquareQuantile(0.95, 3), 7.814728, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 4), 13.276704, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 8), 15.507313, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 10), 29.588298, 1e-5);
  // The median, near the series/fraction switch (mpmath: root of gammainc(15, 0, x/2) = 0.5).
  EXPECT_NEAR(ChiSquareQuantile(0.5, 30), 29.336032, 1e-5);
  EXPECT_EQ(ChiSquareQuantile(0.99, 0), 0.0);
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(1.0, 3)));
}

TEST(InverseNormalCdf, KnownValues) {
  EXPECT_NEAR(InverseNormalCdf(0.5), 0.0, 1e-16);
  EXPECT_NEAR(InverseNormalCdf(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(InverseNormalCdf(0.025), -1.959963984540054, 1e-14);
  EXPECT_NEAR(InverseNormalCdf(0.8413447460685429), 1.0, 1e-13);
  EXPECT_NEAR(InverseNormalCdf(1e-10), -6.361340902404056, 1e-12);
  EXPECT_NEAR(InverseNormalCdf(0.9999), 3.719016485455709, 1e-11);
  EXPECT_EQ(InverseNormalCdf(0.0), -INFINITY);
  EXPECT_EQ(InverseNormalCdf(1.0), INFINITY);
  EXPECT_TRUE(std::isnan(InverseNormalCdf(1.5)));
  EXPECT_TRUE(std::isnan(InverseNormalCdf(NAN)));
}

TEST(InverseNormalCdf, InvertsTheCdf) {
  for (double p = 1e-6; p < 1.0; p += 0.0137) {
    const double x = InverseNormalCdf(p);
    const double back = 0.5 * std::erfc(-x / std::sqrt(2.0));
    EXPECT_LT(RelDiff(back, p), 1e-13) << p;
  }
}

TEST(Diagnostics, MatchArviZOracle) {
  const auto chains = LoadChains();
  const Csv expected = ReadCsv(ReferencePath("mcmc_diag_expected.csv"));
  ASSERT_EQ(expected.header.size(), 7u);
  ASSERT_EQ(expected.rows.size(), 4u);
  for (const auto& row : expected.rows) {
    const std::string& name = row[0];
    ASSERT_TRUE(chains.count(name)) << name;
    const Eigen::MatrixXd& x = chains.at(name);
    ASSERT_EQ(x.rows(), 500);
    ASSERT_EQ(x.cols(), 4);
    ASSERT_TRUE(x.allFinite());
    const std::map<std::string, double> got = {
        {"rhat_rank", RankRhat(x)}, {"rhat_split", SplitRhat(x)}, {"ess_bulk", EssBulk(x)},
        {"ess_tail", EssTail(x)},   {"mcse_mean", McseMean(x)},   {"mcse_sd", McseSd(x)}};
    for (size_t j = 1; j < expected.header.size(); ++j) {
      const std::string& key = expected.header[j];
      const double want = std::stod(row[j]);
      EXPECT_LT(RelDiff(got.at(key), want), kRelTol) << name << " " << key << ": got " << got.at(key)
                                                    << " want " << want;
    }
  }
}

TEST(Diagnostics, EbfmiMatchesArviZOracle) {
  const auto chains = LoadChains();
  const Csv expected = ReadCsv(ReferencePath("mcmc_diag_expected_bfmi.csv"));
  const Eigen::VectorXd bfmi = Ebfmi(chains.at("energy"));
  ASSERT_EQ(bfmi.size(), static_cast<Eigen::Index>(expected.rows.size()));
  for (const auto& row : expected.rows) {
    const int c = std::stoi(row[0]) - 1;
    EXPECT_LT(RelDiff(bfmi[c], std::stod(row[1])), kRelTol) << "chain " << c + 1;
  }
}

TEST(Diagnostics, EbfmiOfKnownSeries) {
  // Alternating 0, 1: five squared differences of 1, sum of squared deviations 6/4.
  Eigen::MatrixXd e(6, 2);
  e.col(0) << 0, 1, 0, 1, 0, 1;
  // Ramp 1..6: five squared differences of 1, sum of squared deviations 17.5.
  e.col(1) << 1, 2, 3, 4, 5, 6;
  const Eigen::VectorXd b = Ebfmi(e);
  EXPECT_DOUBLE_EQ(b[0], 5.0 / 1.5);
  EXPECT_DOUBLE_EQ(b[1], 5.0 / 17.5);
  Eigen::MatrixXd constant = Eigen::MatrixXd::Constant(10, 1, 3.0);
  EXPECT_TRUE(std::isnan(Ebfmi(constant)[0]));
}

TEST(Diagnostics, NanForConstantOrNonFinite) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Constant(100, 4, 2.5);
  EXPECT_TRUE(std::isnan(RankRhat(c)));
  EXPECT_TRUE(std::isnan(SplitRhat(c)));
  EXPECT_TRUE(std::isnan(EssBulk(c)));
  EXPECT_TRUE(std::isnan(EssTail(c)));
  EXPECT_TRUE(std::isnan(McseMean(c)));
  EXPECT_TRUE(std::isnan(McseSd(c)));
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(100, 4);
  EXPECT_FALSE(std::isnan(EssBulk(x)));
  x(3, 2) = NAN;
  EXPECT_TRUE(std::isnan(EssBulk(x)));
  EXPECT_TRUE(std::isnan(RankRhat(x)));
  x(3, 2) = INFINITY;
  EXPECT_TRUE(std::isnan(EssTail(x)));
  EXPECT_TRUE(std::isnan(SplitRhat(Eigen::MatrixXd::Random(3, 4))));
}

TEST(Diagnostics, QuantileIsNumpyLinear) {
  Eigen::MatrixXd x(5, 1);
  x << 5, 1, 4, 2, 3;
  EXPECT_DOUBLE_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.05), 1.2);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.95), 4.8);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 5.0);
}

TEST(Diagnostics, SummaryOfIidNormal) {
  const auto chains = LoadChains();
  const ParameterSummary s = Summarize(chains.at("iid_normal"), "iid_normal");
  EXPECT_EQ(s.name, "iid_normal");
  EXPECT_LT(std::abs(s.mean), 4 * s.mcse_mean);
  EXPECT_LT(std::abs(s.sd - 1.0), 4 * s.mcse_sd);
  EXPECT_LT(s.q05, s.q50);
  EXPECT_LT(s.q50, s.q95);
  EXPECT_LT(RelDiff(s.rhat, 1.000672554), kRelTol);
  EXPECT_LT(RelDiff(s.ess_bulk, 1888.231221), kRelTol);
}

}  // namespace
}  // namespace ste::diagnostics
