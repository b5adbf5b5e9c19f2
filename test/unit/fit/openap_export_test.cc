// The fitted clean polar in OpenAP's drag-polar YAML layout.
#include "ste/fit/openap_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

namespace ste::fit {
namespace {

// "key: value" pairs of the YAML text by their dotted path (one level of
// nesting, as in OpenAP's files); comments dropped.
std::map<std::string, std::string> Entries(const std::string& yaml) {
  std::map<std::string, std::string> out;
  std::istringstream in(yaml);
  std::string line, section;
  while (std::getline(in, line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const bool nested = line[0] == ' ';
    std::string key = line.substr(0, colon), value = line.substr(colon + 1);
    key.erase(0, key.find_first_not_of(' '));
    value.erase(0, value.find_first_not_of(' '));
    value.erase(value.find_last_not_of(' ') + 1);
    if (!nested) section = key;
    out[nested ? section + "." + key : key] = value;
  }
  return out;
}

PhaseRow Row(EstimateSource source) {
  PhaseRow r;
  r.typecode = "B738";
  r.n_flights = 3;
  r.source = source;
  r.cd0_clean = 0.0213456;
  r.cd0_sd = 0.0012;
  r.k = 0.0418663;
  r.k_sd = 0.0031;
  r.e = 0.92;
  r.e_sd = NAN;
  return r;
}

TEST(OpenapExport, FileNameIsTheLowerCaseType) { EXPECT_EQ(OpenapDragPolarFileName("B738"), "b738.yml"); }

TEST(OpenapExport, CarriesTheFittedValuesInOpenapsKeys) {
  const std::string y = OpenapDragPolarYaml(Row(EstimateSource::kPosterior), "Boeing 737-800", "ste_fit test");
  const auto e = Entries(y);
  EXPECT_EQ(e.at("aircraft"), "Boeing 737-800");
  EXPECT_EQ(e.at("clean"), "");
  EXPECT_NEAR(std::stod(e.at("clean.cd0")), 0.0213456, 5e-7);
  EXPECT_NEAR(std::stod(e.at("clean.k")), 0.0418663, 5e-7);
  EXPECT_NEAR(std::stod(e.at("clean.e")), 0.92, 5e-7);
  EXPECT_EQ(e.at("clean.cd0").find('e'), std::string::npos) << "no exponent: YAML 1.1 reads 1e-05 as text";
  EXPECT_NE(y.find("cd0:         0.021346   # posterior mean, sd 0.0012"), std::string::npos) << y;
  EXPECT_NE(y.find("# posterior mean, sd not available"), std::string::npos) << y;
  EXPECT_NE(y.find("from 3 flights"), std::string::npos) << y;
  const std::string m = OpenapDragPolarYaml(Row(EstimateSource::kMap), "", "ste_fit test");
  EXPECT_EQ(Entries(m).at("aircraft"), "B738");
  EXPECT_NE(m.find("# MAP, Laplace, sd 0.0031"), std::string::npos) << m;
}

TEST(OpenapExport, QuotesANameThatIsNotAPlainScalar) {
  const auto e = Entries(OpenapDragPolarYaml(Row(EstimateSource::kMap), "Test: \"jet\"", "g"));
  EXPECT_EQ(e.at("aircraft"), "\"Test: \\\"jet\\\"\"");
}

}  // namespace
}  // namespace ste::fit
