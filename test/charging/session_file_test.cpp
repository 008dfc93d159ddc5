// The scenario file: exact round trip, the shipped default is what the sampler draws for
// config/fleet.yaml, and bad lines are ConfigErrors naming the file and the line.
#include <gtest/gtest.h>

#include <algorithm>

#include "config/config_error.hpp"
#include "charging/data/csv_reader.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/scenario/session_file.hpp"
#include "charging/scenario/session_sampler.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

void ExpectEqual(const std::vector<Session>& a, const std::vector<Session>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].station, b[k].station) << k;
    EXPECT_EQ(a[k].arrival_slot, b[k].arrival_slot) << k;
    EXPECT_EQ(a[k].departure_slot, b[k].departure_slot) << k;
    EXPECT_EQ(a[k].energy_kwh, b[k].energy_kwh) << k;  // exact: shortest round-trip printing
    EXPECT_EQ(a[k].battery_kwh, b[k].battery_kwh) << k;
    EXPECT_EQ(a[k].max_power_kw, b[k].max_power_kw) << k;
    EXPECT_EQ(a[k].ev_model, b[k].ev_model) << k;
  }
}

TEST(SessionFile, RoundTripIsExact) {
  const std::vector<Session> sessions = {
      {0, 3, 10, 12.345, 57.5, 11, "Tesla Model 3"},
      {0, 10, 11, 0.1 + 0.2, 39, 3.6, "Nissan Leaf"},  // 0.30000000000000004
      {2, 4, 7, 1.0 / 3.0, 64.8, 11, "Kia Niro"},
  };
  const std::string text = SessionsCsv(sessions, {"a comment", "seed 5"});
  ExpectEqual(ParseSessionsCsv(text, "mem.csv", 3), sessions);
  const CsvFile csv = CsvFile::Parse(text, "mem.csv", true);
  ASSERT_EQ(csv.comments().size(), 2u);
  EXPECT_EQ(csv.comments()[1], "seed 5");
}

TEST(SessionFile, ShippedScenarioIsTheSamplerOutputOfFleetYaml) {
  const FleetConfig config = LoadFleetConfig(testing::FleetYaml(), {});
  ASSERT_FALSE(config.sessions_file.empty());
  const std::vector<Session> shipped = ReadSessionsFile(config.sessions_file, config.stations);
  const FleetData data = LoadFleetData(config.data);
  ExpectEqual(SampleSessions(config.sampling, data, config.station_specs, config.clock), shipped);
  int stations_with_sessions = 0;
  for (int i = 0; i < config.stations; ++i)
    stations_with_sessions += std::any_of(shipped.begin(), shipped.end(), [&](const Session& s) { return s.station == i; });
  EXPECT_EQ(stations_with_sessions, 40);
  const CsvFile csv = CsvFile::Read(config.sessions_file, true);
  bool seed_noted = false;
  for (const auto& c : csv.comments()) seed_noted = seed_noted || c.find("seed " + std::to_string(config.sampling.seed)) != std::string::npos;
  EXPECT_TRUE(seed_noted) << "the header comment must note the seed";
}

void ExpectBadLine(const std::string& body, int line, const std::string& key, const std::string& words) {
  const std::string text = "# scenario\nstation,arrival_slot,departure_slot,energy_kwh,battery_kwh,max_power_kw,ev_model\n" + body;
  try {
    ParseSessionsCsv(text, "bad.csv", 4);
    ADD_FAILURE() << "no error for:\n" << body;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "bad.csv");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(SessionFile, BadLinesNameTheFileLineAndColumn) {
  const std::string ok = "0,1,5,3,50,11,A\n";
  ExpectBadLine(ok + "1,9,9,3,50,11,B\n", 4, "departure_slot", "after the arrival");
  ExpectBadLine(ok + "4,1,5,3,50,11,B\n", 4, "station", "[0, 4)");
  ExpectBadLine(ok + "1,1,5,three,50,11,B\n", 4, "energy_kwh", "'three'");
  ExpectBadLine(ok + "1,1,5,3,0,11,B\n", 4, "battery_kwh", "in (0, 1000] kWh");
  ExpectBadLine(ok + "1,1,5,-1,50,11,B\n", 4, "energy_kwh", "in [0, battery_kwh = 50] kWh");
  ExpectBadLine(ok + "1,1,5,3,50,B\n", 4, "", "7 comma-separated fields");
  ExpectBadLine(ok + "1,1.5,5,3,50,11,B\n", 4, "arrival_slot", "integer");
  ExpectBadLine(ok + "1,0,9,3,50,11,B\n0,4,8,3,50,11,C\n", 5, "arrival_slot", "line 3");
}

TEST(SessionFile, WrongHeaderAndMissingFile) {
  try {
    ParseSessionsCsv("station,arrival,departure\n", "h.csv", 0);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(std::string(e.what()).find("expected the header"), std::string::npos);
  }
  EXPECT_THROW(ReadSessionsFile("/nonexistent/sessions.csv", 0), ConfigError);
}

}  // namespace
}  // namespace pevsched
