// P(t) = transformer rating - the households' base load, checked against the house columns
// read here with a naive CSV split.
#include <gtest/gtest.h>

#include <map>

#include "charging/scenario/grid_power.hpp"
#include "charging/data/pev_data.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

using testing::DataDir;

const std::map<int64_t, std::vector<double>>& CsvLoads() {
  static const std::map<int64_t, std::vector<double>> rows = [] {
    std::map<int64_t, std::vector<double>> m;
    for (const auto& row : testing::NaiveCsvRows(DataDir() / "residential_loads_15min_2019.csv")) {
      std::vector<double> v;
      for (size_t c = 1; c < row.size(); ++c) v.push_back(std::stod(row[c]));
      m[std::stoll(row[0])] = v;
    }
    return m;
  }();
  return rows;
}

const HouseLoads& Loads() {
  static const HouseLoads loads =
      LoadHouseLoads((DataDir() / "residential_loads_15min_2019.csv").string(), 2019);
  return loads;
}

ScenarioClock ClockAt(const std::string& date) {
  LocalTime t;
  EXPECT_TRUE(ParseLocalTime(date, &t, nullptr));
  return ScenarioClock(t);
}

TEST(PevGridPower, RatingMinusTheSumOfEveryHouseAtTheSameCalendarSlot) {
  // 2023-06-05 reads 2019-06-05: day 155 of 2019 counted from 0 (151 days Jan..May, + 4).
  const ScenarioClock clock = ClockAt("2023-06-05");
  const GridSupplyOptions grid{200.0, 25};
  ASSERT_EQ(CsvLoads().begin()->second.size(), 25u);
  for (int64_t t = 0; t < 3 * kSlotsPerDay; t += 7) {
    const auto& houses = CsvLoads().at(155 * kSlotsPerDay + t);
    double sum = 0.0;
    for (double v : houses) sum += v;
    EXPECT_NEAR(AvailablePowerKw(grid, Loads(), clock, t), 200.0 - sum, 1e-9) << "slot " << t;
  }
}

TEST(PevGridPower, FewerHousesUseTheFirstColumns) {
  const ScenarioClock clock = ClockAt("2023-01-09");  // 2019-01-09: day 8
  const GridSupplyOptions grid{50.0, 3};
  const int64_t t = 70;
  const auto& houses = CsvLoads().at(8 * kSlotsPerDay + t);
  EXPECT_NEAR(AvailablePowerKw(grid, Loads(), clock, t), 50.0 - (houses[0] + houses[1] + houses[2]), 1e-9);
}

TEST(PevGridPower, MoreHousesThanColumnsReuseProfilesOneDayEarlier) {
  const ScenarioClock clock = ClockAt("2023-06-10");  // 2019-06-10: day 160
  const GridSupplyOptions grid{300.0, 27};             // 25 columns + houses 0, 1 of the day before
  const int64_t t = 75;
  const auto& today = CsvLoads().at(160 * kSlotsPerDay + t);
  const auto& yesterday = CsvLoads().at(159 * kSlotsPerDay + t);
  double sum = yesterday[0] + yesterday[1];
  for (double v : today) sum += v;
  EXPECT_NEAR(AvailablePowerKw(grid, Loads(), clock, t), 300.0 - sum, 1e-9);
}

TEST(PevGridPower, DatesOutsideTheShippedWeeksWrapKeepingTheTimeOfDay) {
  // 2023-03-01 is 2019 day 59, after the January block (days 0..20): 59 mod 21 = 17.
  const ScenarioClock clock = ClockAt("2023-03-01");
  const GridSupplyOptions grid{100.0, 25};
  const int64_t t = 40;
  const auto& houses = CsvLoads().at(17 * kSlotsPerDay + t);
  double sum = 0.0;
  for (double v : houses) sum += v;
  EXPECT_NEAR(AvailablePowerKw(grid, Loads(), clock, t), 100.0 - sum, 1e-9);
}

TEST(PevGridPower, OptionsValidation) {
  std::string error;
  EXPECT_TRUE((GridSupplyOptions{150.0, 25}).IsValid(&error));
  EXPECT_FALSE((GridSupplyOptions{0.0, 25}).IsValid(&error));
  EXPECT_NE(error.find("transformer_kw"), std::string::npos);
  EXPECT_FALSE((GridSupplyOptions{10.0, -1}).IsValid(&error));
}

}  // namespace
}  // namespace pevsched
