// The JSON files' writer: schema_version first, and text that is not UTF-8 replaced
// (U+FFFD per invalid byte) in keys and values, so that no input stops a run at its output.
#include "internal/json_output.h"

#include <gtest/gtest.h>

#include <string>

namespace ste::internal {
namespace {

const std::string kReplacement = "\xEF\xBF\xBD";  // U+FFFD, written out by hand

TEST(VersionedJson, SchemaVersionComesFirst) {
  nlohmann::json j;
  j["a"] = 1;
  j["schema_version"] = 99;  // the writer's own version wins
  const std::string text = VersionedJson(j, -1);  // compact
  EXPECT_EQ(text.rfind("{\"schema_version\":" + std::to_string(kJsonSchemaVersion), 0), 0u) << text;
  EXPECT_EQ(text.back(), '\n');
}

TEST(VersionedJson, TextThatIsNotUtf8IsReplacedInKeysAndValues) {
  nlohmann::json j;
  j["file"] = "fl\xFFght.csv";
  j["by_flight"]["c\xC3\x28"] = "caf\xC3\xA9";  // an invalid key; a valid two-byte value kept
  std::string text;
  ASSERT_NO_THROW(text = VersionedJson(j, 2));
  const nlohmann::json back = nlohmann::json::parse(text);
  EXPECT_EQ(back["file"], "fl" + kReplacement + "ght.csv");
  ASSERT_TRUE(back["by_flight"].contains("c" + kReplacement + "("));
  EXPECT_EQ(back["by_flight"]["c" + kReplacement + "("], "caf\xC3\xA9");
}

TEST(VersionedJson, OnlyObjectsAreDocuments) {
  EXPECT_THROW(VersionedJson(nlohmann::json::array(), 2), std::invalid_argument);
}

}  // namespace
}  // namespace ste::internal
