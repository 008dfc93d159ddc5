// chargers.source: ocpp (docs/ocpp.md "The station's side"): a horizon's sessions come from the
// stations' pev-charger state files, what they received from the meter, a charger offline or
// ignoring its profiles has its full power kept off P(t), and each station hands its committed
// row to its endpoint. The charger files are written here through the endpoint's own writer
// (charger_state.hpp); every expected slot, energy and time is computed here from the inputs.
#include <gtest/gtest.h>

#include "charger/charger_state.hpp"
#include "charger/commit_file.hpp"
#include "charger/utc_time.hpp"
#include "charging/state/station_state.hpp"
#include "fleet/ocpp_sessions.hpp"
#include "support/in_process_fleet.hpp"

namespace pevsched::in_process_test {
namespace {

// config/fleet.yaml's fleet.start, 2023-06-05 00:00 in Amsterdam (CEST), in UTC.
constexpr int64_t kSlotZeroUtc = 1685916000;  // 2023-06-04T22:00:00Z
constexpr int64_t kK = 64;                    // config/fleet.yaml's horizon
constexpr int64_t kBoundary = kSlotZeroUtc + kK * 900;

charger::Transaction Tx(const std::string& id, int64_t started, int64_t departure, double need_wh) {
  charger::Transaction t;
  t.id = id;
  t.started_utc = started;
  t.departure_utc = departure;
  t.need_wh = need_wh;
  t.needs_source = "declared";
  t.meter_start_wh = 50000;  // a lifetime register: session energy is the difference
  t.register_wh = 50000;
  return t;
}

void WriteCharger(const fs::path& state, int station, std::vector<charger::Transaction> txs, bool online) {
  charger::ChargerState s;
  s.station = station;
  s.charge_point_id = "CP" + std::to_string(station);
  for (charger::Transaction& t : txs) s.transactions[t.id] = t;
  charger::SaveChargerState(state.string(), s);
  const nlohmann::json counters = {{"connected", online}, {"written_utc", charger::NowUtc()}};
  std::ofstream(charger::CountersPath(state.string(), station)) << counters.dump();
}

// Station 0: plugged in 100 s into slot 60 (so planned from 61), declared to leave 300 s into
// slot 70 (so gone at 70), 10 kWh asked, 2 kWh metered. Station 1: came and went before k.
// Station 2: plugged in after k's boundary (the next horizon's). Station 3: ignores its
// profiles. Station 4: no endpoint at all. The rest: online, nothing plugged in.
void WriteFleetOfChargers(const fs::path& state) {
  fs::create_directories(state);
  charger::Transaction a = Tx("7", kSlotZeroUtc + 60 * 900 + 100, kSlotZeroUtc + 70 * 900 + 300, 10000);
  a.register_wh = 52000;
  WriteCharger(state, 0, {a}, true);
  charger::Transaction gone = Tx("3", kSlotZeroUtc + 40 * 900, kSlotZeroUtc + 80 * 900, 8000);
  gone.ended_utc = kSlotZeroUtc + 50 * 900 + 1;
  WriteCharger(state, 1, {gone}, true);
  WriteCharger(state, 2, {Tx("tx-2", kBoundary + 1, kBoundary + 7200, 5000)}, true);
  charger::Transaction wild = Tx("9", kSlotZeroUtc + 62 * 900, kSlotZeroUtc + 90 * 900, 20000);
  wild.uncontrolled = true;
  WriteCharger(state, 3, {wild}, true);
  for (int i = 5; i < 8; ++i) WriteCharger(state, i, {}, true);
}

std::vector<std::string> OcppFleet() { return SmallFleet(60, {"chargers.source=ocpp"}); }

TEST(OcppSessions, AHorizonKnowsWhatTheChargersSayAndReservesTheUncontrolled) {
  const fs::path dir = Scratch("ocpp_sessions");
  WriteFleetOfChargers(dir / "state");
  const FleetProcess fp = LoadFleet(OcppFleet(), dir / "state");
  const FleetProcess file = LoadFleet(SmallFleet(60), dir / "empty");  // the same feeder, no chargers
  const FleetHorizon& h = fp.horizon;
  ASSERT_EQ(fp.sessions.size(), 3u);  // stations 0, 1 and 3; station 2's is not here yet
  const int s0 = h.session_of_station[0];
  ASSERT_GE(s0, 0);
  const Session& s = fp.sessions[s0];
  EXPECT_EQ(s.arrival_slot, 61);
  EXPECT_EQ(s.departure_slot, 70);
  EXPECT_DOUBLE_EQ(fp.state.delivered_kwh[s0], fp.station_specs[0].eta * 2.0);
  for (int t = 0; t < h.problem.slots; ++t) EXPECT_EQ(h.problem.IsActive(0, t), t < 70 - kK) << t;
  const auto& target = std::get<PevStationCost>(h.problem.costs[0]).targets.at(0);
  EXPECT_DOUBLE_EQ(target.energy_kwh, 10.0 - fp.station_specs[0].eta * 2.0);
  EXPECT_EQ(h.session_of_station[1], -1);  // left at the boundary after its end, slot 51
  EXPECT_EQ(h.session_of_station[2], -1);
  // Stations 3 and 4 are planned nothing, and their ratings are off P(t) in every slot.
  const double reserved = fp.station_specs[3].p_max_kw + fp.station_specs[4].p_max_kw;
  for (int t = 0; t < h.problem.slots; ++t) {
    EXPECT_FALSE(h.problem.IsActive(3, t));
    EXPECT_FALSE(h.problem.IsActive(4, t));
    EXPECT_DOUBLE_EQ(h.problem.b[t], std::max(file.horizon.problem.b[t] - reserved, 0.0)) << t;
  }
}

TEST(OcppSessions, EachStationHandsItsCommittedRowToItsCharger) {
  const fs::path dir = Scratch("ocpp_commit");
  const fs::path state = dir / "state";
  WriteFleetOfChargers(state);
  const FleetProcess fp = LoadFleet(OcppFleet(), state);
  const FleetProcess file = LoadFleet(SmallFleet(60), dir / "empty");
  const FleetRun r = RunFleet(fp, dir / "out", state);
  ASSERT_TRUE(r.errors.empty());
  ASSERT_EQ(r.grid.exit, ServiceExit::kOk);
  const nlohmann::json plan = ReadJson(dir / "out" / "plan.json");
  ASSERT_TRUE(plan["committed"].get<bool>());
  const double reserved = fp.station_specs[3].p_max_kw + fp.station_specs[4].p_max_kw;
  for (int i = 0; i < fp.horizon.stations; ++i) {
    const charger::Commit c = charger::ReadCommit(charger::CommitPath(state.string(), i));
    EXPECT_EQ(c.start_utc, kBoundary) << i;
    EXPECT_EQ(c.slot_seconds, 900);
    EXPECT_EQ(c.x_kw, plan["x_kw"][i].get<std::vector<double>>()) << i;
  }
  // What the reserved chargers may draw still fits: the plan leaves their full power free.
  for (int t = 0; t < fp.horizon.problem.slots; ++t) {
    double planned = 0.0;
    for (int i = 0; i < fp.horizon.stations; ++i) planned += plan["x_kw"][i][t].get<double>();
    EXPECT_EQ(plan["x_kw"][3][t].get<double>(), 0.0);
    const double feeder = file.horizon.problem.b[t];
    if (feeder >= reserved) {
      EXPECT_LE(planned + reserved, feeder + 1e-6) << t;
    }
  }
}

// Within the meter's resolution the station's record of what its charger took stands for the
// meter (a whole-Wh register cannot tell them apart); past it, the meter wins. Station 0 metered
// 2 kWh drawn (52000 - 50000 Wh); its record says 2 kWh plus 0.6 Wh, then plus 2 Wh.
TEST(OcppSessions, TheRecordStandsForTheMeterWithinItsResolutionOnly) {
  for (const double extra_wh : {0.6, 2.0}) {
    const fs::path dir = Scratch("ocpp_meter_resolution");
    WriteFleetOfChargers(dir / "state");
    const FleetProcess before = LoadFleet(OcppFleet(), dir / "state");
    const int s0 = before.horizon.session_of_station[0];
    const double eta = before.station_specs[0].eta;
    StationState record;
    record.station = 0;
    const double p61 = 4.0, p62 = 4.0 + extra_wh / 1000.0 / 0.25;  // kW: 1 kWh, then 1 kWh + extra
    record.committed[61] = {s0, p61, eta * 0.25 * p61, "plan"};
    record.committed[62] = {s0, p62, eta * 0.25 * p62, "plan"};
    record.committed[63] = {s0, 0.0, 0.0, "plan"};
    SaveStationState((dir / "state").string(), record);
    const FleetProcess fp = LoadFleet(OcppFleet(), dir / "state");
    const double recorded = eta * 0.25 * (p61 + p62), metered = eta * 2.0;
    EXPECT_DOUBLE_EQ(fp.state.delivered_kwh[s0], extra_wh < 1.0 ? recorded : metered) << extra_wh;
    EXPECT_EQ(DeliveredKwh(metered, recorded, eta * 1e-3), extra_wh < 1.0 ? recorded : metered);
  }
}

TEST(OcppSessions, ACorruptChargerFileIsBadInputNamingIt) {
  const fs::path dir = Scratch("ocpp_corrupt");
  WriteFleetOfChargers(dir / "state");
  std::ofstream(charger::ChargerStatePath((dir / "state").string(), 5)) << "{\"station\": 5, \"transactions\": [";
  try {
    LoadFleet(OcppFleet(), dir / "state");
    FAIL() << "a corrupt charger file was read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("charger_5.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pevsched::in_process_test
