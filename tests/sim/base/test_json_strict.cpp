#include "sim/base/json_strict.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace relnav {
namespace {

std::string nested(int depth, char open, char close) {
  return std::string(static_cast<size_t>(depth), open) + std::string(static_cast<size_t>(depth), close);
}

std::string error_of(const std::string& text) {
  try {
    parse_json_strict(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(JsonStrict, ReadsOrdinaryJson) {
  const auto j = parse_json_strict(R"({"a": [1, {"b": 2}], "c": {"a": 3}})");
  EXPECT_EQ(j["a"][1]["b"], 2);
  EXPECT_EQ(j["c"]["a"], 3);  // the same key in different objects is fine
  EXPECT_EQ(parse_json_strict(nested(kMaxJsonDepth, '[', ']')).dump().size(), 2u * kMaxJsonDepth);
}

TEST(JsonStrict, DeepNestingIsRefusedWithoutExhaustingTheStack) {
  for (const auto& text : {nested(kMaxJsonDepth + 1, '[', ']'), nested(200000, '[', ']'),
                           std::string(200000, '['), [] {
                             std::string s;
                             for (int i = 0; i < 100000; ++i) s += "{\"a\":";
                             return s + "1" + std::string(100000, '}');
                           }()}) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find("nested deeper than 64 levels"), std::string::npos) << e.substr(0, 200);
  }
}

TEST(JsonStrict, DuplicateKeysAndBadTextAreOneLineErrors) {
  EXPECT_EQ(error_of(R"({"lr": 1, "lr": 2})"), "not accepted JSON: key \"lr\" appears twice in one object");
  EXPECT_NE(error_of(R"({"x": {"y": 1, "y": 1}})").find("\"y\" appears twice"), std::string::npos);
  for (const std::string text : {"", "{", "{\"a\":}", "[1,]", "{\"a\n\": 1", "nul", "{} x"}) {
    const std::string e = error_of(text);
    EXPECT_EQ(e.rfind("not valid JSON (", 0), 0u) << text;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace relnav
