// The session sampler: determinism, one charger per station, physical limits, and the
// empirical arrival and EV-model frequencies against the ElaadNL files read here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "charging/data/pev_data.hpp"
#include "charging/scenario/session_sampler.hpp"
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

ScenarioClock ClockAt(const std::string& date) {
  LocalTime t;
  EXPECT_TRUE(ParseLocalTime(date, &t, nullptr));
  return ScenarioClock(t);
}

std::vector<StationSpec> Stations(int n) {
  std::vector<StationSpec> s(n);
  for (int i = 0; i < n; ++i) s[i].p_max_kw = (i % 3 == 0) ? 22.0 : (i % 3 == 1 ? 11.0 : 3.7);
  return s;
}

bool Same(const Session& a, const Session& b) {
  return a.station == b.station && a.arrival_slot == b.arrival_slot && a.departure_slot == b.departure_slot &&
         a.energy_kwh == b.energy_kwh && a.ev_model == b.ev_model;
}

TEST(SessionSampling, SameSeedSameSessionsOtherSeedOthers) {
  SessionSamplingOptions o;
  o.seed = 11;
  o.days = 2;
  const auto clock = ClockAt("2023-06-05");
  const auto a = SampleSessions(o, Data(), Stations(30), clock);
  const auto b = SampleSessions(o, Data(), Stations(30), clock);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 30u);
  for (size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(Same(a[k], b[k])) << k;
  o.seed = 12;
  const auto c = SampleSessions(o, Data(), Stations(30), clock);
  size_t same = 0;
  for (size_t k = 0; k < std::min(a.size(), c.size()); ++k) same += Same(a[k], c[k]);
  EXPECT_LT(same, a.size() / 4);
  // A station's sessions do not depend on how many stations there are.
  o.seed = 11;
  const auto fewer = SampleSessions(o, Data(), Stations(10), clock);
  for (size_t k = 0; k < fewer.size(); ++k) EXPECT_TRUE(Same(fewer[k], a[k])) << k;
}

TEST(SessionSampling, OneEvPerChargerAndEnergiesWithinBatteryAndStay) {
  SessionSamplingOptions o;
  o.seed = 3;
  o.days = 3;
  o.arrivals_per_day = 4;  // many collisions, so dropping is exercised
  const auto stations = Stations(300);
  const auto sessions = SampleSessions(o, Data(), stations, ClockAt("2023-06-09"));
  const nlohmann::json specs = nlohmann::json::parse(testing::ReadText(DataDir() / "elaad_ev_specs.json"));
  std::map<int, int64_t> free_from;
  size_t capped_by_stay = 0;
  for (const Session& s : sessions) {
    ASSERT_TRUE(specs.contains(s.ev_model)) << s.ev_model;
    const auto& spec = specs[s.ev_model];
    EXPECT_EQ(s.battery_kwh, spec["battery_capacity"].get<double>());
    EXPECT_EQ(s.max_power_kw, spec["max_ac_charge_power"].get<double>());
    EXPECT_GT(s.departure_slot, s.arrival_slot);
    EXPECT_GE(s.arrival_slot, 0);
    EXPECT_LT(s.arrival_slot, 3 * 96);
    if (free_from.count(s.station)) {
      EXPECT_GE(s.arrival_slot, free_from[s.station]) << "overlap at station " << s.station;
    }
    free_from[s.station] = s.departure_slot;
    const double power = std::min(stations[s.station].p_max_kw, s.max_power_kw);
    const double stay_limit = stations[s.station].eta * power * 0.25 * static_cast<double>(s.departure_slot - s.arrival_slot);
    EXPECT_GE(s.energy_kwh, 0.0);
    EXPECT_LE(s.energy_kwh, s.battery_kwh);
    EXPECT_LE(s.energy_kwh, stay_limit + 1e-12);
    capped_by_stay += s.energy_kwh > stay_limit - 0.002;
  }
  EXPECT_GT(capped_by_stay, 0u) << "the stay cap should bind for some short sessions";
  EXPECT_GT(sessions.size(), 300u * 3);
}

// Share of arrivals per hour of the day from the ElaadNL CSV column `kind`.
std::vector<double> HourShares(const std::string& file, int column) {
  std::vector<double> hour(24, 0.0);
  double total = 0.0;
  const auto rows = testing::NaiveCsvRows(DataDir() / file);
  for (size_t r = 0; r < rows.size(); ++r) {
    const double v = std::stod(rows[r][column]);
    hour[r / 4] += v;
    total += v;
  }
  for (double& h : hour) h /= total;
  return hour;
}

std::vector<double> SampledHourShares(const std::string& date, const std::string& kind, int stations) {
  SessionSamplingOptions o;
  o.seed = 2024;
  o.arrivals_per_day = 1;  // nothing to drop, so arrivals follow the curve exactly
  o.charger_kind = kind;
  const auto sessions = SampleSessions(o, Data(), Stations(stations), ClockAt(date));
  EXPECT_EQ(sessions.size(), static_cast<size_t>(stations));
  std::vector<double> hour(24, 0.0);
  for (const Session& s : sessions) hour[(s.arrival_slot % 96) / 4] += 1.0 / stations;
  return hour;
}

TEST(SessionSampling, ArrivalHoursFollowTheElaadCurveOfTheDay) {
  const int n = 20000;  // share std <= 0.0035, so 0.012 is > 3.4 sigma
  const auto weekday = HourShares("elaad_distribution-of-arrival.csv", 1);  // private
  const auto weekend = HourShares("elaad_distribution-of-arrival-weekend.csv", 2);  // public
  const auto monday = SampledHourShares("2023-06-05", "private", n);
  const auto saturday = SampledHourShares("2023-06-10", "public", n);
  double weekday_vs_saturday = 0.0;
  for (int h = 0; h < 24; ++h) {
    EXPECT_NEAR(monday[h], weekday[h], 0.012) << "weekday private, hour " << h;
    EXPECT_NEAR(saturday[h], weekend[h], 0.012) << "weekend public, hour " << h;
    weekday_vs_saturday = std::max(weekday_vs_saturday, std::fabs(weekday[h] - saturday[h]));
  }
  EXPECT_GT(weekday_vs_saturday, 0.03) << "the curves must differ for the test to mean anything";
}

TEST(SessionSampling, EvModelsFollowRegistrations) {
  SessionSamplingOptions o;
  o.seed = 9;
  o.arrivals_per_day = 1;
  const int n = 20000;
  const auto sessions = SampleSessions(o, Data(), Stations(n), ClockAt("2023-06-06"));
  const nlohmann::json specs = nlohmann::json::parse(testing::ReadText(DataDir() / "elaad_ev_specs.json"));
  double total = 0.0;
  for (const auto& [name, spec] : specs.items()) total += spec["number_of_registrations"].get<double>();
  std::map<std::string, double> seen;
  for (const Session& s : sessions) seen[s.ev_model] += 1.0 / static_cast<double>(sessions.size());
  for (const auto& [name, spec] : specs.items())
    EXPECT_NEAR(seen[name], spec["number_of_registrations"].get<double>() / total, 0.01) << name;
}

TEST(SessionSampling, WorkplacesSeeNoWeekendArrivals) {
  SessionSamplingOptions o;
  o.charger_kind = "workplace";
  o.days = 7;
  const auto sessions = SampleSessions(o, Data(), Stations(50), ClockAt("2023-06-05"));  // Mon..Sun
  ASSERT_FALSE(sessions.empty());
  for (const Session& s : sessions) EXPECT_LT(s.arrival_slot, 5 * 96) << "arrival on a weekend";
}

TEST(SessionSampling, ConnectionTimeModelGivesLongPrivateStays) {
  SessionSamplingOptions o;
  o.stay_model = StayModel::kConnectionTime;
  const auto sessions = SampleSessions(o, Data(), Stations(500), ClockAt("2023-06-05"));
  double mean_h = 0.0;
  for (const Session& s : sessions) mean_h += 0.25 * static_cast<double>(s.departure_slot - s.arrival_slot);
  mean_h /= static_cast<double>(sessions.size());
  // The private connection-time table's mean is the mean of its 101 rows' trapezoids.
  const auto rows = testing::NaiveCsvRows(DataDir() / "elaad_distribution-of-connection-time.csv");
  double table_mean = 0.0;
  for (size_t r = 0; r + 1 < rows.size(); ++r) table_mean += 0.005 * (std::stod(rows[r][1]) + std::stod(rows[r + 1][1]));
  EXPECT_NEAR(mean_h, table_mean, 0.15 * table_mean);
}

TEST(SessionSampling, BuildingBlocksNormaliseAndInterpolate) {
  const std::vector<double> w = {0.0, 1.0, 3.0, 0.0};  // percent-like, not normalised
  EXPECT_EQ(SampleIndex(w, 0.01), 1);
  EXPECT_EQ(SampleIndex(w, 0.249), 1);
  EXPECT_EQ(SampleIndex(w, 0.251), 2);
  EXPECT_EQ(SampleIndex(w, 0.999999), 2);
  std::vector<double> table(101);
  for (int p = 0; p <= 100; ++p) table[p] = 100.0 - p;  // p % reach at least 100 - p
  EXPECT_DOUBLE_EQ(SampleExceedance(table, 0.5), 50.0);
  EXPECT_NEAR(SampleExceedance(table, 0.255), 74.5, 1e-12);
  EXPECT_NEAR(SampleExceedance(table, 0.999999), 0.0001, 1e-9);
}

TEST(SessionSampling, OptionsAndDataChecks) {
  SessionSamplingOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  EXPECT_TRUE(CheckSamplingData(o, Data(), &error)) << error;
  o.charger_kind = "garage";
  EXPECT_FALSE(CheckSamplingData(o, Data(), &error));
  EXPECT_NE(error.find("garage"), std::string::npos);
  o.days = 0;
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace pevsched
