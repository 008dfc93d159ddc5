// ApplyCharge: what a committed slot does to an EV, checked against the physics it encodes.
#include "charging/state/charging.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace pevsched {
namespace {

Session Ev() {
  Session s;
  s.station = 2;
  s.arrival_slot = 10;
  s.departure_slot = 20;
  s.energy_kwh = 5.0;
  s.battery_kwh = 60.0;
  s.max_power_kw = 7.4;
  return s;
}

StationSpec Charger() {
  StationSpec c;
  c.p_max_kw = 11.0;
  c.eta = 0.9;
  return c;
}

TEST(ApplyCharge, NothingFlowsWhileUnpluggedOrWithNoSession) {
  const Session ev = Ev();
  EXPECT_EQ(ApplyCharge(nullptr, Charger(), 12, 5.0, 0.0).power_kw, 0.0);
  EXPECT_EQ(ApplyCharge(&ev, Charger(), 9, 5.0, 0.0).power_kw, 0.0);   // before arrival
  EXPECT_EQ(ApplyCharge(&ev, Charger(), 20, 5.0, 0.0).power_kw, 0.0);  // departure is exclusive
  EXPECT_GT(ApplyCharge(&ev, Charger(), 19, 5.0, 0.0).power_kw, 0.0);
}

TEST(ApplyCharge, ClipsToTheSmallerOfChargerAndEvLimitAndNeverDischarges) {
  const Session ev = Ev();
  EXPECT_DOUBLE_EQ(ApplyCharge(&ev, Charger(), 12, 11.0, 0.0).power_kw, 7.4);
  StationSpec weak = Charger();
  weak.p_max_kw = 3.7;
  EXPECT_DOUBLE_EQ(ApplyCharge(&ev, weak, 12, 11.0, 0.0).power_kw, 3.7);
  EXPECT_EQ(ApplyCharge(&ev, Charger(), 12, -0.3, 0.0).power_kw, 0.0);
  EXPECT_EQ(ApplyCharge(&ev, Charger(), 12, std::nan(""), 0.0).power_kw, 0.0);
  EXPECT_DOUBLE_EQ(ApplyCharge(&ev, Charger(), 12, INFINITY, 0.0).power_kw, 7.4);  // flat out
}

TEST(ApplyCharge, StoresEtaTimesSlotEnergyAndStopsWhenTheRequestIsMet) {
  const Session ev = Ev();
  const AppliedCharge a = ApplyCharge(&ev, Charger(), 12, 4.0, 0.0);
  EXPECT_DOUBLE_EQ(a.energy_kwh, 0.9 * 0.25 * 4.0);
  // 0.5 kWh of room left: the EV draws only what stores 0.5 kWh.
  const AppliedCharge b = ApplyCharge(&ev, Charger(), 12, 7.0, 4.5);
  EXPECT_NEAR(b.energy_kwh, 0.5, 1e-12);
  EXPECT_NEAR(b.power_kw, 0.5 / (0.9 * 0.25), 1e-12);
  EXPECT_EQ(ApplyCharge(&ev, Charger(), 12, 7.0, 5.0).power_kw, 0.0);
}

// A station whose charger is known draws what that charger takes of the plan: rounded down to
// 0.1 of its unit (checked here against integer tenths), 0 under the EV's minimum current, and
// then the EV's limit and room as before.
TEST(ApplyCharge, AKnownChargerTakesThePlanRoundedDownInItsUnit) {
  const Session ev = Ev();
  StationSpec watts = Charger();
  watts.charger = ocpp::ChargerResolution{ocpp::RateUnit::kW, 3, 230.0, 0.0};
  EXPECT_DOUBLE_EQ(ApplyCharge(&ev, watts, 12, 3.12345678, 0.0).power_kw, 3.1234);  // 3123.4 W
  EXPECT_DOUBLE_EQ(ApplyCharge(&ev, watts, 12, 3.1234, 0.0).power_kw, 3.1234);      // on the grid: kept
  StationSpec amps = Charger();
  amps.charger = ocpp::ChargerResolution{ocpp::RateUnit::kA, 3, 230.0, 6.0};
  for (int tenths = 60; tenths <= 106; ++tenths) {  // 6.0 .. 10.6 A per phase, 0.69 kW per A
    const double on_grid = tenths * 0.069;
    const double p = ApplyCharge(&ev, amps, 12, on_grid + 0.05, 0.0).power_kw;  // 0.05 kW < one step
    EXPECT_NEAR(p, std::min(on_grid, 7.4), 1e-12) << tenths;
    EXPECT_LE(p, on_grid + 0.05);  // down, never up
  }
  EXPECT_EQ(ApplyCharge(&ev, amps, 12, 4.13, 0.0).power_kw, 0.0);  // 5.98 A < 6 A: a pause, not a stall
  EXPECT_DOUBLE_EQ(ApplyCharge(&ev, amps, 12, INFINITY, 0.0).power_kw, 7.4);  // flat out, still the EV's limit
  // The room still binds after the rounding: 0.5 kWh left stores exactly 0.5.
  EXPECT_NEAR(ApplyCharge(&ev, amps, 12, 7.0, 4.5).energy_kwh, 0.5, 1e-12);
  // The same rule as the profiles pev-charger sends: the charger's limit, back in kW.
  for (double kw : {0.0, 1.4, 3.7, 4.2, 7.36025})
    EXPECT_EQ(ApplyCharge(&ev, amps, 12, kw, 0.0).power_kw,
              std::min(ocpp::LimitToKw(ocpp::LimitInUnit(kw, *amps.charger), *amps.charger), 7.4));
}

TEST(SessionPluggedAt, FindsTheStationsSessionCoveringTheSlot) {
  std::vector<Session> sessions = {Ev(), Ev()};
  sessions[1].arrival_slot = 30;
  sessions[1].departure_slot = 40;
  EXPECT_EQ(SessionPluggedAt(sessions, 2, 10), 0);
  EXPECT_EQ(SessionPluggedAt(sessions, 2, 25), -1);
  EXPECT_EQ(SessionPluggedAt(sessions, 2, 39), 1);
  EXPECT_EQ(SessionPluggedAt(sessions, 1, 12), -1);
}

}  // namespace
}  // namespace pevsched
