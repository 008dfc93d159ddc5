// Loading config/data: the shipped files load with the shapes the files have, and every kind
// of bad file is a ConfigError naming the file, the line and what was expected.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "config/config_error.hpp"
#include "charging/data/pev_data.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

using testing::DataDir;

TEST(PevData, ShippedFilesLoadWithTheirShapes) {
  DataFiles files;
  files.dir = DataDir().string();
  const FleetData d = LoadFleetData(files);
  EXPECT_EQ(d.day_ahead.index.rows(), testing::NaiveCsvRows(DataDir() / files.day_ahead).size());
  EXPECT_EQ(d.day_ahead.index.blocks.size(), 2u) << "January and June weeks";
  EXPECT_EQ(d.house_loads.index.rows(), testing::NaiveCsvRows(DataDir() / files.house_loads).size());
  EXPECT_EQ(d.house_loads.houses.size(), 25u);
  EXPECT_EQ(d.elaad.arrival_weekday.kinds, (std::vector<std::string>{"private", "public", "workplace"}));
  EXPECT_EQ(d.elaad.arrival_weekend.kinds, (std::vector<std::string>{"private", "public"}));
  EXPECT_EQ(d.elaad.arrival_weekday.values[0].size(), 96u);
  EXPECT_EQ(d.elaad.energy_kwh.values[2].size(), 101u);
  EXPECT_EQ(d.elaad.stay_weight.size(), 24u);
  EXPECT_EQ(d.elaad.stay_weight[0].size(), 48u);
  EXPECT_EQ(d.ev_models.size(), 13u);
  EXPECT_EQ(d.tou.size(), 3u);
  EXPECT_TRUE(d.HasTariff("nl_day_ahead"));
  EXPECT_TRUE(d.HasTariff("pge_a10"));
}

// Writes `text` as `name` in a temp dir, runs `load` and expects a ConfigError at `line`.
template <class Load>
void ExpectError(const std::string& name, const std::string& text, Load load, int line, const std::string& words) {
  const auto path = testing::Scratch("data") / name;
  testing::WriteText(path, text);
  try {
    load(path.string());
    ADD_FAILURE() << "no error for " << name;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string() + ":" + std::to_string(line)), std::string::npos) << e.what();
  }
}

TEST(PevData, BadPriceRowsNameTheLine) {
  const std::string head = "datetime_utc,price_eur_per_mwh\n2023-01-01T00:00:00Z,1\n2023-01-01T01:00:00Z,2\n";
  ExpectError("p1.csv", head + "2023-01-01T02:00:00Z,abc\n", LoadDayAheadPrices, 4, "'price_eur_per_mwh': expected a finite number");
  ExpectError("p2.csv", head + "2023-01-01T00:00:00Z,3\n", LoadDayAheadPrices, 4, "ascending");
  ExpectError("p3.csv", head + "2023-01-01 02:00,3\n", LoadDayAheadPrices, 4, "whole UTC hour");
  ExpectError("p4.csv", "time,price\n", LoadDayAheadPrices, 1, "expected the header 'datetime_utc,price_eur_per_mwh'");
}

TEST(PevData, BadHouseLoadsNameTheLine) {
  auto load = [](const std::string& p) { return LoadHouseLoads(p, 2019); };
  ExpectError("h1.csv", "slot,house_00_kw\n0,1.0\n1,nan\n", load, 3, "'house_00_kw'");
  ExpectError("h2.csv", "slot,house_00_kw\n0,1.0\n1\n", load, 3, "2 comma-separated fields");
  ExpectError("h3.csv", "slot,house_00_kw\n40000,1.0\n", load, 2, "slot of 2019");
  ExpectError("h4.csv", "when,house_00_kw\n0,1\n", load, 1, "'slot,<house>_kw,...'");
}

TEST(PevData, BadElaadCurvesNameTheLine) {
  std::string arrival = "\"Arrival time\",\"private\"\r\n";
  for (int q = 0; q < 96; ++q) {
    char hhmm[16];
    std::snprintf(hhmm, sizeof hhmm, "\"%02d:%02d\"", q / 4, q == 5 ? 20 : 15 * (q % 4));  // row 5 is wrong
    arrival += std::string(hhmm) + ",1\r\n";
  }
  ExpectError("a1.csv", arrival, LoadArrivalCurves, 7, "expected '01:15'");
  std::string energy = "\"Percentage of charging events\",\"private\"\n";
  for (int p = 0; p <= 100; ++p) energy += std::to_string(p) + "," + std::to_string(p == 50 ? 90 : 100 - p) + "\n";
  ExpectError("e1.csv", energy, LoadExceedanceCurves, 52, "do not increase");
  ExpectError("e2.csv", "\"Percentage of charging events\",\"private\"\n0,1\n", LoadExceedanceCurves, 1, "101 rows");
}

const char* kTariff = R"({
  "name": "T",
  "schedule": [
    {"id": "Summer", "effective_start": "05-01", "effective_end": "10-31", "dow_mask": "ALL",
     "times": [0, 12], "tariffs": [0.1, 0.2]},
    {"id": "Winter", "effective_start": "11-01", "effective_end": "4-30", "dow_mask": "ALL",
     "times": [0], "tariffs": [0.1]}
  ]
})";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(PevData, BadTariffJsonNamesTheLineAndKey) {
  auto load = [](const std::string& p) { return LoadTouTariff(p, "t"); };
  const auto dir = testing::Scratch("tariff_ok");
  testing::WriteText(dir / "ok.json", kTariff);
  EXPECT_EQ(LoadTouTariff((dir / "ok.json").string(), "t").schedules.size(), 2u);
  ExpectError("t1.json", Replace(kTariff, "[0, 12]", "[0, 12, 6]"), load, 5, "'schedule[0].times': expected ascending hours");
  ExpectError("t2.json", Replace(kTariff, "\"ALL\",\n     \"times\": [0]", "\"SUNDAYS\",\n     \"times\": [0]"), load, 6, "'schedule[1].dow_mask'");
  ExpectError("t3.json", Replace(kTariff, "[0.1, 0.2]", "[0.1]"), load, 5, "one price per period");
  ExpectError("t4.json", Replace(kTariff, "\"4-30\"", "\"3-31\""), load, 3, "none covers 04-01");
  ExpectError("t5.json", Replace(kTariff, "\"name\": \"T\",", "\"name\": \"T\""), load, 3, "not valid YAML");
  ExpectError("t6.json", Replace(kTariff, "\"05-01\"", "\"13-01\""), load, 4, "'MM-DD'");
}

TEST(PevData, BadEvSpecNamesTheModelAndLine) {
  const std::string spec = "{\n  \"Car A\": {\n    \"number_of_registrations\": 10,\n    \"battery_capacity\": -5,\n"
                           "    \"max_ac_charge_power\": 11\n  }\n}\n";
  ExpectError("ev1.json", spec, LoadEvModels, 4, "'Car A.battery_capacity'");
  ExpectError("ev2.json", Replace(spec, "\"max_ac_charge_power\": 11", "\"max_ac\": 11"), LoadEvModels, 2,
              "'Car A.max_ac_charge_power': missing");
}

TEST(PevData, MissingFileIsAConfigError) {
  DataFiles files;
  files.dir = "/nonexistent/data";
  try {
    LoadFleetData(files);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/data/nl_day_ahead_prices_2023.csv");
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace pevsched
