// ApplyCharge: what a committed slot does to an EV, checked against the physics it encodes.
#include "charging/state/charging.hpp"

#include <gtest/gtest.h>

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
