// src/config/json_file: state files read strictly. Errors name the file, the line and column of
// the offending value (found here by searching the text the test wrote), the dotted key path and
// what was expected; nothing a file holds escapes as anything but a ConfigError.
#include "config/json_file.hpp"

#include <string>

#include <gtest/gtest.h>

#include "config/config_error.hpp"
#include "error_of.hpp"
#include "support/files.hpp"
#include "support/scratch.hpp"

namespace pevsched {
namespace {

const std::string kText =
    "{\n"
    "  \"station\": 3,\n"
    "  \"committed\": {\n"
    "    \"70\": {\"power_kw\": 7.5, \"session\": 2.0},\n"
    "    \"71\": {\"power_kw\": \"fast\", \"extra\": 1}\n"
    "  },\n"
    "  \"slots\": [10, 11, 12]\n"
    "}\n";

// 1-based line and column of the first occurrence of `needle` in kText.
std::pair<int, int> PositionOf(const std::string& needle) {
  const size_t at = kText.find(needle);
  int line = 1, column = 1;
  for (size_t i = 0; i < at; ++i) {
    if (kText[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

using testing::ErrorOf;

const JsonFile& File() {
  static const JsonFile f = JsonFile::Parse(kText, "charger_0.json");
  return f;
}

TEST(JsonFile, ReadsIntegersNumbersAndStringsInRange) {
  EXPECT_EQ(File().Integer({"station"}, 0, 10), 3);
  EXPECT_EQ(File().Number({"committed", "70", "power_kw"}, 0, 22, "kW"), 7.5);
  EXPECT_EQ(File().Integer({"slots", "2"}, 0, 95), 12);
}

TEST(JsonFile, AWrongValueIsNamedByKeyPathLineAndColumn) {
  const ConfigError e = ErrorOf([] { File().Number({"committed", "71", "power_kw"}, 0, 22, "kW"); });
  EXPECT_EQ(e.file(), "charger_0.json");
  EXPECT_EQ(e.key(), "committed.71.power_kw");
  const auto [line, column] = PositionOf("\"fast\"");
  EXPECT_EQ(e.line(), line);
  EXPECT_EQ(e.column(), column);
  EXPECT_NE(std::string(e.what()).find("expected a finite number in [0, 22] kW"), std::string::npos) << e.what();
}

// 2.0 is a number but not a JSON integer; an integer out of range names the range.
TEST(JsonFile, IntegersAreJsonIntegersInsideTheirRange) {
  const ConfigError real = ErrorOf([] { File().Integer({"committed", "70", "session"}, 0, 100); });
  EXPECT_EQ(real.key(), "committed.70.session");
  EXPECT_EQ(real.line(), PositionOf("2.0").first);
  const ConfigError range = ErrorOf([] { File().Integer({"station"}, 0, 2); });
  EXPECT_NE(std::string(range.what()).find("expected an integer in [0, 2], got 3"), std::string::npos) << range.what();
}

TEST(JsonFile, MissingKeysAndEntriesAreNamed) {
  EXPECT_EQ(ErrorOf([] { File().At({"committed", "72"}); }).key(), "committed.72");
  EXPECT_EQ(ErrorOf([] { File().At({"slots", "3"}); }).key(), "slots.3");
  EXPECT_EQ(ErrorOf([] { File().At({"station", "x"}); }).key(), "station");  // 3 holds no keys
}

// A file whose shape differs from the reader's (an array where keys were expected) is bad
// input like any other, not an exception of another kind.
TEST(JsonFile, AnArrayAskedForAKeyIsAConfigError) {
  const ConfigError e = ErrorOf([] { File().At({"slots", "power_kw"}); });
  EXPECT_EQ(e.file(), "charger_0.json");
  EXPECT_EQ(e.key(), "slots.power_kw");
}

TEST(JsonFile, AnUnknownKeyOfAnObjectIsRefused) {
  EXPECT_NO_THROW(File().Object({"committed", "70"}, {"power_kw", "session"}));
  const ConfigError e = ErrorOf([] { File().Object({"committed", "71"}, {"power_kw", "session"}); });
  EXPECT_EQ(e.key(), "committed.71.extra");
  EXPECT_EQ(e.line(), PositionOf("\"extra\"").first);
}

TEST(JsonFile, TextThatIsNotJsonIsRefusedAtItsLine) {
  const ConfigError e = ErrorOf([] { JsonFile::Parse("{\n  \"a\": 1,\n  \"b\": ]\n}\n", "day.json"); });
  EXPECT_EQ(e.file(), "day.json");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
}

TEST(JsonFile, ReadNamesAMissingFile) {
  const testing::ScratchDir dir("json_read");
  testing::WriteText(dir / "s.json", kText);
  EXPECT_EQ(JsonFile::Read((dir / "s.json").string()).Integer({"station"}, 0, 10), 3);
  const ConfigError e = ErrorOf([&] { JsonFile::Read((dir / "gone.json").string()); });
  EXPECT_EQ(e.file(), (dir / "gone.json").string());
}

TEST(JsonPosition, FindsNestedValuesAndFallsBackToTheInnermostThatExists) {
  EXPECT_EQ(JsonPosition(kText, {"committed", "71", "power_kw"}), PositionOf("\"fast\""));
  EXPECT_EQ(JsonPosition(kText, {"slots", "1"}), PositionOf("11"));
  EXPECT_EQ(JsonPosition(kText, {"committed", "99"}), PositionOf("{\n    \"70\""));
  // Text that is no JSON (never handed over by JsonFile, which parses first) still gets a line of its own.
  EXPECT_LE(JsonPosition("not json", {"a"}).first, 1);
}

}  // namespace
}  // namespace pevsched
