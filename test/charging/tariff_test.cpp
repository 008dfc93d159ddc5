// Tariff lookups against the shipped files, read here independently: the day-ahead CSV by a
// naive split, the TOU JSON with nlohmann-json (the code under test reads it with yaml-cpp).
// Which schedule applies to a date is decided by hand in each case.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "charging/data/pev_data.hpp"
#include "charging/model/scenario_clock.hpp"
#include "charging/scenario/tariff.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

using testing::DataDir;

const FleetData& Data() {
  static const FleetData data = [] {
    DataFiles files;
    files.dir = DataDir().string();
    return LoadFleetData(files);
  }();
  return data;
}

LocalTime At(const std::string& text) {
  LocalTime t;
  std::string error;
  EXPECT_TRUE(ParseLocalTime(text, &t, &error)) << error;
  return t;
}

// Slot of local time `when` for a clock starting at `start`.
int64_t SlotOf(const ScenarioClock& clock, const LocalTime& when) {
  return (when.date - clock.start().date).count() * kSlotsPerDay +
         (when.minute_of_day - clock.start().minute_of_day) / kSlotMinutes;
}

double CsvPrice(const std::string& utc) {
  static const std::map<std::string, double> prices = [] {
    std::map<std::string, double> m;
    for (const auto& row : testing::NaiveCsvRows(DataDir() / "nl_day_ahead_prices_2023.csv"))
      m[row[0]] = std::stod(row[1]);
    return m;
  }();
  const auto it = prices.find(utc);
  EXPECT_NE(it, prices.end()) << utc;
  return it == prices.end() ? NAN : it->second;
}

TEST(TariffTest, DayAheadIsTheUtcHourOfTheCsvInEurPerKwh) {
  const ScenarioClock june(At("2023-06-05"));
  // CEST: local 13:15 is 11:15Z; 00:00 is 22:00Z the day before.
  EXPECT_DOUBLE_EQ(PricePerKwh(Data(), kDayAheadTariff, june, SlotOf(june, At("2023-06-05T13:15"))),
                   CsvPrice("2023-06-05T11:00:00Z") / 1000.0);
  EXPECT_DOUBLE_EQ(PricePerKwh(Data(), kDayAheadTariff, june, SlotOf(june, At("2023-06-06T00:00"))),
                   CsvPrice("2023-06-05T22:00:00Z") / 1000.0);
  // CET in January: local 08:45 is 07:45Z.
  const ScenarioClock january(At("2023-01-10"));
  EXPECT_DOUBLE_EQ(PricePerKwh(Data(), kDayAheadTariff, january, SlotOf(january, At("2023-01-10T08:45"))),
                   CsvPrice("2023-01-10T07:00:00Z") / 1000.0);
}

TEST(TariffTest, DayAheadOutsideTheShippedWeeksWrapsIntoABlockAtTheSameHour) {
  // 2023-01-01 00:30 local = 2022-12-31T23:30Z, before the first shipped hour: it wraps into
  // the January block (3 weeks, whole days), i.e. the block's last day at 23:00Z.
  const ScenarioClock clock(At("2023-01-01"));
  EXPECT_DOUBLE_EQ(PricePerKwh(Data(), kDayAheadTariff, clock, 2), CsvPrice("2023-01-21T23:00:00Z") / 1000.0);
  // 2023-03-01 12:00 CET = 11:00Z lies between the blocks and wraps into the one before it:
  // 59 days after its first day (Jan 1), 59 mod 21 = 17 -> Jan 18, 11:00Z.
  const ScenarioClock march(At("2023-03-01"));
  EXPECT_DOUBLE_EQ(PricePerKwh(Data(), kDayAheadTariff, march, SlotOf(march, At("2023-03-01T12:00"))),
                   CsvPrice("2023-01-18T11:00:00Z") / 1000.0);
}

// The price of `file`'s schedule `id` at `hour`, by hand from the JSON.
double JsonTou(const std::string& file, const std::string& id, double hour) {
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(DataDir() / file));
  for (const auto& s : j["schedule"]) {
    if (s["id"] != id) continue;
    double price = NAN;
    for (size_t k = 0; k < s["times"].size(); ++k)
      if (s["times"][k].get<double>() <= hour) price = s["tariffs"][k].get<double>();
    return price;
  }
  ADD_FAILURE() << "no schedule " << id << " in " << file;
  return NAN;
}

double Tou(const std::string& tariff, const std::string& when) {
  const LocalTime t = At(when);
  return PricePerKwh(Data(), tariff, ScenarioClock(LocalTime{t.date, 0}), t.minute_of_day / kSlotMinutes);
}

TEST(TariffTest, SceTouEv4BySeasonDayKindAndHour) {
  const std::string f = "tariff_sce_tou_ev_4_march_2019.json";
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_4", "2023-06-05T13:00"), JsonTou(f, "Summer-Weekday", 13.0));  // Monday
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_4", "2023-06-05T07:45"), JsonTou(f, "Summer-Weekday", 7.75));
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_4", "2023-06-10T13:00"), JsonTou(f, "Summer-Weekend", 13.0));  // Saturday
  // Winter runs 10-01 .. 05-31 inclusive, over New Year.
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_4", "2023-05-31T18:00"), JsonTou(f, "Winter-Weekday", 18.0));
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_4", "2023-06-01T23:45"), JsonTou(f, "Summer-Weekday", 23.75));
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_4", "2023-01-10T12:30"), JsonTou(f, "Winter-Weekday", 12.5));
  EXPECT_NE(JsonTou(f, "Summer-Weekday", 13.0), JsonTou(f, "Summer-Weekend", 13.0)) << "the cases must tell them apart";
}

TEST(TariffTest, SceTouEv8PeakStartsAtFour) {
  const std::string f = "tariff_sce_tou_ev_8_june_2019.json";
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_8", "2023-06-05T15:45"), JsonTou(f, "Summer-Weekday", 15.75));
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_8", "2023-06-05T16:00"), JsonTou(f, "Summer-Weekday", 16.0));
  EXPECT_NE(JsonTou(f, "Summer-Weekday", 15.75), JsonTou(f, "Summer-Weekday", 16.0));
  EXPECT_DOUBLE_EQ(Tou("sce_tou_ev_8", "2023-01-14T08:00"), JsonTou(f, "Winter", 8.0));  // ALL days
}

TEST(TariffTest, PgeA10HalfHourPeriodsAndFirstMatchInWinter) {
  const std::string f = "tariff_pge_a10_tou_aug_2019.json";
  EXPECT_DOUBLE_EQ(Tou("pge_a10", "2023-06-05T08:15"), JsonTou(f, "Summer-Weekday", 8.25));
  EXPECT_DOUBLE_EQ(Tou("pge_a10", "2023-06-05T08:30"), JsonTou(f, "Summer-Weekday", 8.5));
  EXPECT_NE(JsonTou(f, "Summer-Weekday", 8.25), JsonTou(f, "Summer-Weekday", 8.5));
  // Both winter entries say ALL days; the first in the file (Winter-Weekday) wins, also on a
  // Saturday.
  EXPECT_DOUBLE_EQ(Tou("pge_a10", "2023-01-14T09:00"), JsonTou(f, "Winter-Weekday", 9.0));
}

TEST(TariffTest, UnknownTariffIsNaN) {
  EXPECT_TRUE(std::isnan(Tou("no_such_tariff", "2023-06-05T12:00")));
}

TEST(TariffTest, AmsterdamSummerTimeSwitches) {
  // 2023: CEST from Sunday 26 March 02:00 CET to Sunday 29 October 03:00 CEST.
  auto utc_hour_of_day = [](const std::string& when) {
    const int64_t key = UtcHourKey(At(when));
    return ((key % 24) + 24) % 24;
  };
  EXPECT_EQ(utc_hour_of_day("2023-03-26T01:59"), 0);  // CET
  EXPECT_EQ(utc_hour_of_day("2023-03-26T03:00"), 1);  // CEST
  EXPECT_EQ(utc_hour_of_day("2023-10-29T02:30"), 0);  // the repeated hour, read as CEST
  EXPECT_EQ(utc_hour_of_day("2023-10-29T03:00"), 2);  // CET
  EXPECT_EQ(utc_hour_of_day("2023-07-01T12:00"), 10);
  EXPECT_EQ(utc_hour_of_day("2023-12-01T12:00"), 11);
}

}  // namespace
}  // namespace pevsched
