// day.json as pev-day-progress reads it (src/day/day_progress.hpp): a next_slot that is not an
// integer of the day, a horizon key outside it, or a file of another day is a ConfigError naming
// the file, the line and column, and the key; a valid file round-trips and records horizons.
#include "day/day_progress.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "config/config_error.hpp"
#include "support/scratch.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

using testing::Scratch;

// A day.json for slots 64..67 with `next` as next_slot's JSON text (omitted when empty), on line 6.
fs::path Write(const std::string& name, const std::string& next, const std::string& horizons = "{}") {
  const fs::path p = Scratch(name) / "day.json";
  std::ofstream(p) << "{\n \"config\": \"/c/fleet.yaml\",\n \"sets\": [\"fleet.stations=8\"],\n \"from_slot\": 64,\n"
                   << " \"to_slot\": 67,\n" << (next.empty() ? "" : " \"next_slot\": " + next + ",\n")
                   << " \"horizons\": " << horizons << "\n}\n";
  return p;
}

const DayIdentity kDay{"/c/fleet.yaml", {"fleet.stations=8"}, 64, 67};

std::string Refusal(const fs::path& p, const DayIdentity* day = &kDay) {
  try {
    LoadDayProgress(p.string(), day);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << p << " was accepted";
  return "";
}

TEST(DayProgress, NextSlotMustBeAnIntegerOfTheDay) {
  const std::string injected = R"("BASH_VERSINFO[$(id > F)]+66")";
  for (const auto& [next, expected] : std::vector<std::pair<std::string, std::string>>{
           {injected, "expected an integer in [64, 68], got \"BASH_VERSINFO"},
           {"-5", "expected an integer in [64, 68], got -5"},
           {"69", "expected an integer in [64, 68], got 69"},
           {"65.5", "expected an integer in [64, 68], got 65.5"},
           {"\"65\"", "expected an integer in [64, 68], got \"65\""}}) {
    const std::string what = Refusal(Write("next", next));
    EXPECT_NE(what.find("day.json:6:15: key 'next_slot': " + expected), std::string::npos) << what;
  }
  // Missing: named, at the object that lacks it.
  const std::string what = Refusal(Write("missing", ""));
  EXPECT_NE(what.find("day.json:1:1: key 'next_slot': missing required key"), std::string::npos) << what;
}

TEST(DayProgress, HorizonKeysMustBeFinishedSlotsOfTheDay) {
  const std::string ok = R"({"run_horizon_exit": 0, "committed": true, "wall_s": 1.5})";
  EXPECT_NE(Refusal(Write("h_after", "65", "{\"65\": " + ok + "}")).find("key 'horizons.65': expected a finished"),
            std::string::npos);
  EXPECT_NE(Refusal(Write("h_text", "65", "{\"$(id)\": " + ok + "}")).find("key 'horizons.$(id)'"), std::string::npos);
  EXPECT_NE(Refusal(Write("h_exit", "65", R"({"64": {"run_horizon_exit": "x", "committed": true, "wall_s": 1}})"))
                .find("key 'horizons.64.run_horizon_exit'"),
            std::string::npos);
}

TEST(DayProgress, AFileOfAnotherDayIsRefusedNamingTheKey) {
  DayIdentity other = kDay;
  other.to_slot = 70;
  EXPECT_NE(Refusal(Write("other", "65"), &other).find("day.json:5:13: key 'to_slot': belongs to another day"),
            std::string::npos);
  other = kDay;
  other.sets = {};
  EXPECT_NE(Refusal(Write("other_sets", "65"), &other).find("key 'sets': belongs to another day"), std::string::npos);
}

TEST(DayProgress, RoundTripsAndRecordsTheNextHorizonOnly) {
  const fs::path p = Write("valid", "64");
  DayProgress d = LoadDayProgress(p.string(), &kDay);
  EXPECT_EQ(d.next_slot, 64);
  std::ofstream(p.parent_path() / "summary.json") << R"({"committed": true, "wall_s": 2.5, "iterations": 300})";
  RecordHorizon(&d, 64, 0, (p.parent_path() / "summary.json").string());
  EXPECT_THROW(RecordHorizon(&d, 66, 0, "/nonexistent"), ConfigError);  // 65 comes first
  RecordHorizon(&d, 65, 124, "/nonexistent");  // killed at the timeout: no summary
  SaveDayProgress(p.string(), d);
  const DayProgress back = LoadDayProgress(p.string(), &kDay);
  EXPECT_EQ(back.next_slot, 66);
  EXPECT_EQ(back.horizons["64"]["wall_s"].get<double>(), 2.5);
  EXPECT_TRUE(back.horizons["64"]["committed"].get<bool>());
  EXPECT_FALSE(back.horizons["65"]["committed"].get<bool>());
  EXPECT_EQ(back.horizons["65"]["run_horizon_exit"].get<int>(), 124);
}

}  // namespace
}  // namespace pevsched
