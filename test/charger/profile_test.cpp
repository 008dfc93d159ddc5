// Profiles from commits (src/charger/profile.*): units, rounding down to 0.1, periods cut to the
// charger's maximum, stack levels, and both versions' shapes (docs/ocpp.md "Profiles").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "charger/profile.hpp"

namespace pevsched::charger {
namespace {

constexpr int64_t kNewYear2027 = 1798761600;  // 2027-01-01T00:00:00Z (date -u -d @1798761600)

OcppConfig Config(RateUnit unit, int max_periods) {
  OcppConfig c;
  c.rate_unit = unit;
  c.max_periods = max_periods;
  c.stack_level = 2;
  c.phases = 3;
  c.voltage_v = 230;
  return c;
}

TEST(ChargerProfile, RoundsDownToATenthAndKeepsValuesOnTheGrid) {
  for (int64_t n = 0; n <= 200000; n += 7) {
    const double on_grid = static_cast<double>(n) / 10.0;
    EXPECT_EQ(std::llround(RoundDownTenth(on_grid) * 10), n) << on_grid;  // 7.3 stays 7.3
    const double above = on_grid + 0.0999;
    EXPECT_EQ(std::llround(RoundDownTenth(above) * 10), n) << above;  // down, never up
  }
  EXPECT_EQ(RoundDownTenth(7360.25), 7360.2);  // OCPP.md pitfall 4's example
  EXPECT_EQ(RoundDownTenth(-1.0), 0.0);
}

TEST(ChargerProfile, AmpsPerPhaseFromKilowattsRoundedDown) {
  const OcppConfig amps = Config(RateUnit::kA, 24);
  // In tenths of an amp with integer arithmetic: W * 10 / (V * phases), truncated.
  for (int watts = 0; watts <= 22000; watts += 37) {
    const int64_t tenths = int64_t{watts} * 10 / (230 * 3);
    EXPECT_EQ(std::llround(LimitInUnit(watts / 1000.0, amps) * 10), tenths) << watts;
  }
  EXPECT_EQ(LimitInUnit(7.36025, Config(RateUnit::kW, 24)), 7360.2);  // 7360.25 W
  // Back in kW it never exceeds what was committed.
  for (double kw : {0.0, 1.4, 3.7, 7.36025, 11.0, 22.0}) EXPECT_LE(LimitToKw(LimitInUnit(kw, amps), amps), kw + 1e-12);
}

TEST(ChargerProfile, PeriodsMergeEqualNeighboursAndStopAtTheChargersMaximum) {
  TxPlan plan;
  plan.slot_seconds = 900;
  for (int s = 0; s < 96; ++s) plan.x_kw.push_back(s % 3 == 2 ? 0.0 : 3.0 + (s / 3) % 2);  // runs of 2 and 1
  for (int max : {1, 5, 24, 96}) {
    int duration = 0;
    const auto periods = Periods(plan, Config(RateUnit::kW, max), &duration);
    ASSERT_FALSE(periods.empty());
    EXPECT_LE(static_cast<int>(periods.size()), max);
    EXPECT_EQ(periods.front().start_s, 0);
    for (size_t i = 1; i < periods.size(); ++i) {
      EXPECT_GT(periods[i].start_s, periods[i - 1].start_s);
      EXPECT_NE(periods[i].limit, periods[i - 1].limit);  // merged
    }
    // Each period's limit is the committed power of every slot it covers.
    for (size_t i = 0; i < periods.size(); ++i) {
      const int end = i + 1 < periods.size() ? periods[i + 1].start_s : duration;
      for (int t = periods[i].start_s; t < end; t += 900)
        EXPECT_EQ(periods[i].limit, plan.x_kw[t / 900] * 1000.0) << "max " << max << " t " << t;
    }
    if (static_cast<int>(periods.size()) == max && max < 96) {
      EXPECT_LT(duration, 96 * 900);
    }
    if (max == 96) {
      EXPECT_EQ(duration, 96 * 900);
    }
  }
}

TEST(ChargerProfile, TxProfileShapesPerVersion) {
  TxPlan plan{107, "42", 1, kNewYear2027, 900, {7.36025, 3.0, 3.0, 0.0}, kNewYear2027 + 3600 * 8};
  const OcppConfig c = Config(RateUnit::kW, 24);
  const auto v16 = TxProfileRequest(plan, c, ocpp::Version::kOcpp16);
  const auto& p16 = v16.at("csChargingProfiles");
  EXPECT_EQ(v16.at("connectorId"), 1);
  EXPECT_EQ(p16.at("transactionId"), 42);  // an integer in 1.6
  EXPECT_EQ(p16.at("chargingProfileId"), 107);
  EXPECT_EQ(p16.at("stackLevel"), 2);
  EXPECT_EQ(p16.at("chargingProfilePurpose"), "TxProfile");
  EXPECT_EQ(p16.at("chargingProfileKind"), "Absolute");
  EXPECT_EQ(p16.at("validTo"), "2027-01-01T08:00:00Z");
  EXPECT_EQ(p16.at("chargingSchedule").at("startSchedule"), "2027-01-01T00:00:00Z");
  EXPECT_EQ(p16.at("chargingSchedule").at("chargingSchedulePeriod").size(), 3u);
  EXPECT_EQ(p16.at("chargingSchedule").at("chargingSchedulePeriod")[0].at("limit"), 7360.2);
  const auto v201 = TxProfileRequest(plan, c, ocpp::Version::kOcpp201);
  const auto& p201 = v201.at("chargingProfile");
  EXPECT_EQ(v201.at("evseId"), 1);
  EXPECT_EQ(p201.at("transactionId"), "42");  // a string in 2.0.1
  EXPECT_EQ(p201.at("id"), 107);
  ASSERT_TRUE(p201.at("chargingSchedule").is_array());
  EXPECT_EQ(p201.at("chargingSchedule")[0].at("chargingSchedulePeriod"),
            p16.at("chargingSchedule").at("chargingSchedulePeriod"));
}

TEST(ChargerProfile, BootGuardIsATxDefaultProfileAtStackLevelZeroOnConnectorZero) {
  OcppConfig c = Config(RateUnit::kA, 24);
  c.safe_share_kw = 4.14;  // 6 A on three phases at 230 V
  for (auto v : {ocpp::Version::kOcpp16, ocpp::Version::kOcpp201}) {
    const auto r = DefaultProfileRequest(c, v);
    const bool v16 = v == ocpp::Version::kOcpp16;
    EXPECT_EQ(r.at(v16 ? "connectorId" : "evseId"), 0);
    const auto& p = r.at(v16 ? "csChargingProfiles" : "chargingProfile");
    EXPECT_EQ(p.at("stackLevel"), 0);
    EXPECT_EQ(p.at("chargingProfilePurpose"), "TxDefaultProfile");
    const auto& s = v16 ? p.at("chargingSchedule") : p.at("chargingSchedule")[0];
    EXPECT_EQ(s.at("chargingRateUnit"), "A");
    EXPECT_EQ(s.at("chargingSchedulePeriod")[0].at("limit"), 6.0);
  }
}

// Pitfall 3: a composite read in its own unit and phases (3 when left out), and our own
// profile's limit in force now, against hand arithmetic at 230 V.
TEST(ChargerProfile, CompositeAndProfileLimitsAreReadInTheirOwnUnitAndPhases) {
  using nlohmann::json;
  const auto composite = [](const char* unit, json period) {
    return json{{"status", "Accepted"},
                {"schedule", {{"chargingRateUnit", unit}, {"chargingSchedulePeriod", {std::move(period)}}}}};
  };
  const auto v201 = ocpp::Version::kOcpp201;
  EXPECT_DOUBLE_EQ(CompositeLimitKw(composite("W", {{"startPeriod", 0}, {"limit", 7360.2}}), v201, 230)->kw, 7.3602);
  EXPECT_DOUBLE_EQ(CompositeLimitKw(composite("A", {{"startPeriod", 0}, {"limit", 16.0}}), v201, 230)->kw,
                   16.0 * 230 * 3 / 1000);  // numberPhases left out: 3
  const auto one = CompositeLimitKw(composite("A", {{"startPeriod", 0}, {"limit", 16.0}, {"numberPhases", 1}}), v201, 230);
  EXPECT_DOUBLE_EQ(one->kw, 16.0 * 230 / 1000);
  EXPECT_DOUBLE_EQ(one->step_kw, 0.1 * 230 / 1000);
  // 1.6 names it chargingSchedule; anything malformed is no reading, never a throw.
  json v16 = {{"chargingSchedule", composite("W", {{"startPeriod", 0}, {"limit", 11000}})["schedule"]}};
  EXPECT_DOUBLE_EQ(CompositeLimitKw(v16, ocpp::Version::kOcpp16, 230)->kw, 11.0);
  EXPECT_FALSE(CompositeLimitKw(v16, v201, 230));
  EXPECT_FALSE(CompositeLimitKw(composite("kW", {{"startPeriod", 0}, {"limit", 1}}), v201, 230));
  EXPECT_FALSE(CompositeLimitKw(composite("A", {{"startPeriod", 0}, {"limit", "16"}}), v201, 230));
  EXPECT_FALSE(CompositeLimitKw(composite("A", {{"startPeriod", 0}, {"limit", 6}, {"numberPhases", 4}}), v201, 230));
  EXPECT_FALSE(CompositeLimitKw(json::array(), v201, 230));
  // Our TxProfile: periods at 0, 900 and 1800 s; before its start and 1000 s in.
  TxPlan plan;
  plan.transaction_id = "5";
  plan.start_utc = kNewYear2027;
  plan.x_kw = {3.0, 7.0, 11.0};
  for (const auto version : {ocpp::Version::kOcpp16, v201}) {
    const json request = TxProfileRequest(plan, Config(RateUnit::kA, 24), version);
    EXPECT_DOUBLE_EQ(ProfileLimitKw(request, version, kNewYear2027 - 60, 230)->kw, 4.3 * 690 / 1000);  // 3 kW: 4.3 A
    EXPECT_DOUBLE_EQ(ProfileLimitKw(request, version, kNewYear2027 + 1000, 230)->kw, 10.1 * 690 / 1000);  // 7 kW: 10.1 A
  }
}

}  // namespace
}  // namespace pevsched::charger
