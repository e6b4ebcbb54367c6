#include "sim/base/json_strict.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "sim/base/file_io.h"
#include "sim/base/printable.h"
#include "tests/temp_dir_test.h"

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

TEST(JsonStrict, NulBytesAndNulCharactersAreRefused) {
  const std::string raw = std::string("{\"model\": \"sg\"}") + '\0' + "{\"garbage\"";
  EXPECT_EQ(error_of(raw), "not valid JSON (a NUL byte at offset 15)");
  EXPECT_EQ(error_of(R"({"model": "rgb\u0000sg"})"), "not accepted JSON: a string holds a NUL character (\\u0000)");
  EXPECT_EQ(error_of(R"({"a\u0000b": 1})"), "not accepted JSON: a key holds a NUL character (\\u0000)");
  EXPECT_EQ(error_of(R"(["x", ["\u0000"]])"), "not accepted JSON: a string holds a NUL character (\\u0000)");
}

class JsonFile : public TempDirTest {};

TEST_F(JsonFile, FilesAreReadUpToTheCapAndDevicesAreRefusedByName) {
  auto error_of_file = [](const std::filesystem::path& p) -> std::string {
    try {
      read_json_file_strict(p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  write_file_atomic(dir_ / "ok.json", R"({"a": 1})");
  EXPECT_EQ(read_json_file_strict(dir_ / "ok.json")["a"], 1);
  EXPECT_EQ(error_of_file("/dev/zero"), "cannot read /dev/zero: not a regular file");
  {
    std::ofstream big(dir_ / "big.json");
    big << "[" << std::string(kMaxJsonFileBytes, ' ') << "]";
  }
  EXPECT_NE(error_of_file(dir_ / "big.json").find("big.json: 16777218 bytes, over the 16777216-byte limit"),
            std::string::npos)
      << error_of_file(dir_ / "big.json");
  write_file_atomic(dir_ / "bad.json", "{");
  EXPECT_EQ(error_of_file(dir_ / "bad.json").rfind((dir_ / "bad.json").string() + ": not valid JSON", 0), 0u);
  EXPECT_NE(error_of_file(dir_ / "none.json").find("none.json"), std::string::npos);
}

TEST(Printable, EscapesControlCharactersAndCutsLongValuesAtACharacter) {
  EXPECT_EQ(printable(std::string("a\nb\tc") + '\0' + "d\x7f"), "a\\nb\\tc\\x00d\\x7f");
  EXPECT_EQ(printable(std::string(120, 'x')), std::string(120, 'x'));
  EXPECT_EQ(printable(std::string(100000000, 'x')), std::string(120, 'x') + "... (100000000 bytes)");
  // A two-byte UTF-8 character across the cut is left out whole.
  const std::string accents = std::string(119, 'x') + "\xc3\xa9" + "yy";
  EXPECT_EQ(printable(accents), std::string(119, 'x') + "... (123 bytes)");
  EXPECT_EQ(printable("abcdef", 3), "abc... (6 bytes)");
  EXPECT_TRUE(has_control_character("a\rb"));
  EXPECT_FALSE(has_control_character("it's \"fine\" $(x)"));
}

}  // namespace
}  // namespace relnav
