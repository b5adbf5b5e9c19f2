// Text helpers: input text made valid UTF-8 for JSON, and the short prefixes messages echo.
#include "internal/text.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

namespace ste::internal {
namespace {

const std::string kReplacement = "\xEF\xBF\xBD";  // U+FFFD, written out by hand

TEST(ToValidUtf8, ValidTextIsUnchanged) {
  for (const std::string s : {"", "AFR64JN", "caf\xC3\xA9", "\xE2\x82\xAC 5", "\xF0\x9F\x9B\xAB"}) {
    EXPECT_TRUE(IsValidUtf8(s)) << s;
    EXPECT_EQ(ToValidUtf8(s), s);
  }
}

TEST(ToValidUtf8, EachInvalidByteBecomesOneReplacementCharacter) {
  EXPECT_EQ(ToValidUtf8("AFR\xFF" "64"), "AFR" + kReplacement + "64");
  EXPECT_EQ(ToValidUtf8("indicatif\xE9"), "indicatif" + kReplacement);           // Latin-1 e acute
  EXPECT_EQ(ToValidUtf8("\x80\x80"), kReplacement + kReplacement);               // stray continuations
  EXPECT_EQ(ToValidUtf8("\xC0\xAF"), kReplacement + kReplacement);               // overlong '/'
  EXPECT_EQ(ToValidUtf8("\xED\xA0\x80"), kReplacement + kReplacement + kReplacement);  // a surrogate
  EXPECT_EQ(ToValidUtf8("\xF4\x90\x80\x80").size(), 4 * kReplacement.size());    // above U+10FFFF
  EXPECT_EQ(ToValidUtf8("ab\xE2\x82"), "ab" + kReplacement + kReplacement);      // truncated at the end
  EXPECT_FALSE(IsValidUtf8("AFR\xFF"));
}

TEST(ToValidUtf8, ResultAlwaysSerialisesAsJson) {
  std::string all;
  for (int b = 0; b < 256; ++b) all += static_cast<char>(b);
  nlohmann::json j;
  j["text"] = ToValidUtf8(all + all);
  EXPECT_NO_THROW((void)j.dump());
  j["raw"] = all;
  EXPECT_THROW((void)j.dump(), nlohmann::json::type_error);  // what the function is for
}

TEST(ToValidUtf8, VectorOverload) {
  const std::vector<std::string> v = ToValidUtf8(std::vector<std::string>{"ok", "b\xFF"});
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], "ok");
  EXPECT_EQ(v[1], "b" + kReplacement);
}

TEST(ShortPrefix, CutsWithEllipsisAtACharacterBoundary) {
  EXPECT_EQ(ShortPrefix("abc", 3), "abc");
  EXPECT_EQ(ShortPrefix("abcdef", 3), "abc...");
  // "é" is two bytes: a cut after one of them backs off to before the character.
  EXPECT_EQ(ShortPrefix("a\xC3\xA9z", 2), "a...");
  EXPECT_EQ(ShortPrefix(std::string(200 << 20, 'x'), 40).size(), 43u);
}

}  // namespace
}  // namespace ste::internal
