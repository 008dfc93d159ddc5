// src/config/config_node: strict YAML reading. Every error names the file, the line of the
// offending value (counted here from the text the test wrote), the dotted key and what was
// expected; a value set with --set is blamed on that argument; a key nobody read is refused.
#include "config/config_node.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "config/config_error.hpp"
#include "error_of.hpp"
#include "support/files.hpp"
#include "support/scratch.hpp"

namespace pevsched {
namespace {

const std::string kText =
    "seed: 7\n"                  // line 1
    "problem:\n"                 // line 2
    "  agents: eight\n"          // line 3
    "  b: 400\n"                 // line 4
    "runs:\n"                    // line 5
    "  - {dt: 0.02, mode: edge}\n"  // line 6
    "  - {dt: .nan}\n"           // line 7
    "flags: {on: maybe}\n";      // line 8

ConfigNode Root(const std::vector<std::string>& sets = {}) { return ConfigNode::Parse(kText, "cfg.yaml", sets); }

using testing::ErrorOf;

TEST(ConfigNode, ReadsNumbersStringsAndListsWithTheirFallbacks) {
  const ConfigNode root = Root();
  EXPECT_EQ(root.Int("seed"), 7);
  EXPECT_EQ(root.Child("problem").Double("b"), 400.0);
  EXPECT_EQ(root.Int("missing", 3), 3);
  EXPECT_EQ(root.String("missing", "x"), "x");
  const std::vector<ConfigNode> runs = root.Items("runs");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].Double("dt"), 0.02);
  EXPECT_EQ(runs[0].String("mode"), "edge");
  EXPECT_EQ(runs[0].path(), "runs[0]");
}

TEST(ConfigNode, ATypeErrorNamesFileLineKeyAndTheValue) {
  const ConfigNode problem = Root().Child("problem");
  const ConfigError e = ErrorOf([&] { problem.Int("agents"); });
  EXPECT_EQ(e.file(), "cfg.yaml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "problem.agents");
  EXPECT_EQ(std::string(e.what()), "cfg.yaml:3: key 'problem.agents': expected an integer, got 'eight'");
}

TEST(ConfigNode, NonFiniteNumbersAndNonBooleansAreRefused) {
  const ConfigNode root = Root();
  const ConfigError nan = ErrorOf([&] { root.Items("runs")[1].Double("dt"); });
  EXPECT_EQ(nan.line(), 7);
  EXPECT_EQ(nan.key(), "runs[1].dt");
  const ConfigError maybe = ErrorOf([&] { root.Child("flags").Bool("on", false); });
  EXPECT_EQ(maybe.line(), 8);
  EXPECT_NE(std::string(maybe.what()).find("expected true or false, got 'maybe'"), std::string::npos) << maybe.what();
}

TEST(ConfigNode, AMissingRequiredKeyNamesTheMappingItBelongsIn) {
  const ConfigNode problem = Root().Child("problem");
  const ConfigError e = ErrorOf([&] { problem.Double("g"); });
  EXPECT_EQ(e.key(), "problem.g");
  EXPECT_EQ(e.line(), 3);  // the mapping's first line: where the key would go
  EXPECT_NE(std::string(e.what()).find("missing required number"), std::string::npos) << e.what();
}

TEST(ConfigNode, AnUnknownKeyIsRefusedWithTheNearestKnownOne) {
  const ConfigNode problem = ConfigNode::Parse("problem:\n  agents: 8\n  bb: 400\n", "cfg.yaml", {}).Child("problem");
  problem.Int("agents");
  problem.Double("b", 1.0);
  const ConfigError e = ErrorOf([&] { problem.RejectUnknownKeys(); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "problem.bb");
  EXPECT_NE(std::string(e.what()).find("unknown key (did you mean problem.b?)"), std::string::npos) << e.what();
}

TEST(ConfigNode, AValueFromSetIsBlamedOnTheArgumentNotTheFile) {
  const ConfigNode root = Root({"problem.b=lots"});
  const ConfigError e = ErrorOf([&] { root.Child("problem").Double("b"); });
  EXPECT_EQ(e.file(), "--set problem.b=lots");
  EXPECT_EQ(e.line(), 0);
  EXPECT_EQ(e.key(), "problem.b");
  // A key only --set wrote is unknown on the command line, not in the file.
  const ConfigNode typo = Root({"problem.bee=1"});
  const ConfigNode problem = typo.Child("problem");
  problem.Double("b");
  problem.String("agents");
  const ConfigError unknown = ErrorOf([&] { problem.RejectUnknownKeys(); });
  EXPECT_EQ(unknown.file(), "--set problem.bee=1");
  EXPECT_EQ(unknown.key(), "problem.bee");
}

TEST(ConfigNode, MalformedSetsAndYamlAreErrorsNotCrashes) {
  EXPECT_EQ(ErrorOf([] { Root({"no_equals_sign"}); }).file(), "--set no_equals_sign");
  EXPECT_EQ(ErrorOf([] { Root({"=1"}); }).file(), "--set =1");
  const ConfigError yaml = ErrorOf([] { ConfigNode::Parse("a: 1\nb: [1, 2\n", "bad.yaml", {}); });
  EXPECT_EQ(yaml.file(), "bad.yaml");
  EXPECT_GE(yaml.line(), 2);
  EXPECT_EQ(ErrorOf([] { ConfigNode::Parse("- 1\n- 2\n", "list.yaml", {}); }).line(), 1);
}

TEST(ConfigNode, RequireAtMostNamesTheLimitAndTheValue) {
  const ConfigNode problem = Root().Child("problem");
  EXPECT_NO_THROW(problem.RequireAtMost("b", 400.0, 400.0, "kW"));
  const ConfigError e = ErrorOf([&] { problem.RequireAtMost("b", 400.0, 100.0, "kW"); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(std::string(e.what()).find("expected at most 100 kW"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("got 400"), std::string::npos) << e.what();
}

TEST(ConfigNode, LoadReadsTheFileAndNamesItInErrors) {
  const testing::ScratchDir dir("config_node_load");
  testing::WriteText(dir / "c.yaml", kText);
  const ConfigNode root = ConfigNode::Load((dir / "c.yaml").string(), {});
  EXPECT_EQ(root.Int("seed"), 7);
  EXPECT_EQ(ErrorOf([&] { root.Child("problem").Int("agents"); }).file(), (dir / "c.yaml").string());
  EXPECT_EQ(ErrorOf([&] { ConfigNode::Load((dir / "none.yaml").string(), {}); }).file(), (dir / "none.yaml").string());
}

}  // namespace
}  // namespace pevsched
