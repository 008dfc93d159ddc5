// pev-charger's pitfalls 3, 5 and 8 (docs/ocpp.md "The charger simulator") against the
// independent charge points, in both versions, and the station's side of a charger that ignores
// its profiles: the next horizon reserves its full power
// (docs/ocpp.md "Faults keep the feeder safe"). Real processes on their own ports (docs/testing.md "Tests"); expected values come from
// the simulator's inputs and the test's own arithmetic.
#include <gtest/gtest.h>

#include "charger/charger_state.hpp"
#include "charger/commit_file.hpp"
#include "charger/utc_time.hpp"
#include "charger_process.hpp"
#include "charging/horizon/fleet_horizon.hpp"
#include "fleet/fleet_process.hpp"

namespace pevsched::testing {
namespace {

using nlohmann::json;
constexpr int64_t kT0 = 1798761600;  // 2027-01-01T00:00:00Z

json ChargePoint(const std::string& version, json steps) {
  return {{"id", "CP1"}, {"password", kPassword}, {"version", version}, {"steps", std::move(steps)}};
}

std::vector<json> TxProfiles(const json& cp) {
  std::vector<json> out;
  for (const json& p : Events(cp, "profile"))
    if (p["purpose"] == "TxProfile") out.push_back(p);
  return out;
}

void ExpectClean(const json& cp) {
  EXPECT_TRUE(Events(cp, "failure").empty()) << cp.dump();
  EXPECT_TRUE(Events(cp, "error_out").empty()) << cp.dump();
  EXPECT_TRUE(Events(cp, "timeout").empty()) << cp.dump();
}

// Pitfall 5: every profile we send keeps the shape rules a strict charger checks beyond the
// schema (an Absolute profile's startSchedule, periods from 0 ascending, ...). The commit has
// zeros, repeats and changes, so the merged periods are uneven.
void ExpectShapes(const std::string& version, int port) {
  ChargerRun run("shape" + version, port);
  run.WriteConfig("  security_profile: 1\n  max_periods: 5\n");
  charger::WriteCommit(charger::CommitPath(run.state().string(), 0),
                       {kT0, 900, {0.0, 0.0, 7.4, 7.4, 11.0, 0.0, 3.2, 3.2, 3.2, 5.0}});
  ASSERT_TRUE(run.Start());
  const json steps = {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"wait_profile", 10}}};
  const json log = run.Simulate({{"t0_utc", kT0}, {"charge_points", {ChargePoint(version, steps)}}});
  ASSERT_FALSE(log.is_null());
  const json& cp = log["charge_points"][0];
  ExpectClean(cp);
  const auto all = Events(cp, "profile");
  ASSERT_EQ(all.size(), 2u) << cp.dump();  // the boot guard and the TxProfile
  for (const json& p : all) EXPECT_EQ(p["status"], "Accepted") << p.dump();
  const json periods = TxProfiles(cp).at(0)["periods"];  // a copy: the vector is a temporary
  const std::vector<int> starts = {0, 2 * 900, 4 * 900, 5 * 900, 6 * 900};  // where x changes, cut at 5
  ASSERT_EQ(periods.size(), starts.size());
  for (size_t i = 0; i < starts.size(); ++i) EXPECT_EQ(periods[i]["start_period"], starts[i]);
}

TEST(ChargerProcess, ProfilesKeepTheShapeRulesOfAStrictCharger16) { ExpectShapes("1.6", 31112); }
TEST(ChargerProcess, ProfilesKeepTheShapeRulesOfAStrictCharger201) { ExpectShapes("2.0.1", 31113); }

struct CompositeCase {
  std::string endpoint;  // lines of the ocpp: section
  json charger;          // the charge point's composite_* settings
  bool confirmed;        // the answer matches the profile
};

// Pitfall 3: the GetCompositeSchedule answer in the other unit (or with numberPhases left out,
// which means 3) is read in its own unit; a composite that says the charger will draw something
// else is counted, not confirmed.
void ExpectComposites(const std::string& version, int port) {
  const std::vector<CompositeCase> cases = {
      {"", {{"composite_unit", "A"}}, true},                                     // W asked, A answered
      {"  rate_unit: A\n  phases: 1\n", {{"composite_unit", "W"}}, true},        // A asked, W answered
      {"  rate_unit: A\n  phases: 1\n", {{"composite_omit_phases", true}}, false},  // 1 phase, read as 3
      {"", {{"composite_scale", 2}}, false},                                     // it will draw twice the limit
  };
  for (size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE(c);
    ChargerRun run("composite" + version + std::to_string(c), port);
    run.WriteConfig("  security_profile: 1\n" + cases[c].endpoint);
    charger::WriteCommit(charger::CommitPath(run.state().string(), 0), {kT0, 900, {3.3, 3.3, 2.0}});
    ASSERT_TRUE(run.Start());
    json cp = ChargePoint(version, {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"wait_profile", 10}},
                                    {{"sleep", 1.0}}, "heartbeat"});
    cp.update(cases[c].charger);
    const json log = run.Simulate({{"t0_utc", kT0}, {"charge_points", {cp}}});
    ASSERT_FALSE(log.is_null());
    ExpectClean(log["charge_points"][0]);
    ASSERT_EQ(Events(log["charge_points"][0], "composite").size(), 1u) << log.dump();
    run.Stop();
    const json counters = run.Counters();
    EXPECT_EQ(counters["composites_confirmed"], cases[c].confirmed ? 1 : 0) << counters.dump();
    EXPECT_EQ(counters["composite_mismatches"], cases[c].confirmed ? 0 : 1) << counters.dump();
  }
}

TEST(ChargerProcess, ACompositeInTheOtherUnitIsReadInIts16) { ExpectComposites("1.6", 31114); }
TEST(ChargerProcess, ACompositeInTheOtherUnitIsReadInIts201) { ExpectComposites("2.0.1", 31115); }

// Pitfall 8: an EV that takes a limit under its minimum current (6 A per phase here, 4.14 kW
// on three phases at 230 V) as a stop it never resumes from. With ocpp.min_current_a the
// endpoint sends 0 (a pause) for every slot planned under it, so the EV never stalls; without
// it the same commit stalls it (the check can fail).
void ExpectMinimumCurrent(const std::string& version, int port) {
  for (const bool guarded : {true, false}) {
    SCOPED_TRACE(guarded);
    ChargerRun run("mincurrent" + version + (guarded ? "1" : "0"), port);
    run.WriteConfig(std::string("  security_profile: 1\n  max_periods: 96\n") + (guarded ? "  min_current_a: 6\n" : ""));
    charger::WriteCommit(charger::CommitPath(run.state().string(), 0), {kT0, 900, {3.0, 2.0, 0.0, 4.2, 11.0}});
    ASSERT_TRUE(run.Start());
    json cp = ChargePoint(version, {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"wait_profile", 10}}});
    cp["ev_min_current_a"] = 6;
    const json log = run.Simulate({{"t0_utc", kT0}, {"charge_points", {cp}}});
    ASSERT_FALSE(log.is_null());
    const json& c = log["charge_points"][0];
    ExpectClean(c);
    const json periods = TxProfiles(c).at(0)["periods"];
    const std::vector<double> limits = guarded ? std::vector<double>{0.0, 4200.0, 11000.0}
                                               : std::vector<double>{3000.0, 2000.0, 0.0, 4200.0, 11000.0};
    ASSERT_EQ(periods.size(), limits.size()) << periods.dump();
    for (size_t i = 0; i < limits.size(); ++i) EXPECT_DOUBLE_EQ(periods[i]["limit"].get<double>(), limits[i]) << i;
    EXPECT_EQ(Events(c, "ev_stall").size(), guarded ? 0u : 2u) << c.dump();
  }
}

TEST(ChargerProcess, NoLimitUnderTheEvsMinimumCurrent16) { ExpectMinimumCurrent("1.6", 31118); }
TEST(ChargerProcess, NoLimitUnderTheEvsMinimumCurrent201) { ExpectMinimumCurrent("2.0.1", 31119); }

// config/fleet.yaml's slot 0 in UTC (2023-06-05 00:00 CEST), and the horizon the test plans.
constexpr int64_t kSlotZeroUtc = 1685916000;
constexpr int64_t kK = 65;

// A charger that ignores its 3 kW profile and draws 11 kW is found by the endpoint; the next
// horizon, built from the endpoint's own state file, plans nothing for its station and keeps
// its full rating off P(t) in every slot, so what it draws still fits.
void ExpectReserved(const std::string& version, int port) {
  ChargerRun run("reserve" + version, port);
  run.WriteConfig("  security_profile: 1\n");
  const int64_t t0 = kSlotZeroUtc + (kK - 2) * 900;  // plugged in two slots before k
  charger::WriteCommit(charger::CommitPath(run.state().string(), 0), {t0, 900, {3.0, 3.0, 3.0, 3.0}});
  ASSERT_TRUE(run.Start());
  json steps = {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"wait_profile", 10}}};
  for (int t = 300; t <= 1500; t += 300) steps.push_back({{"meter", {{"t", t}, {"register_wh", 11000 * t / 3600}}}});
  json cp = ChargePoint(version, steps);
  cp["ignore_profiles"] = true;
  const json log = run.Simulate({{"t0_utc", t0}, {"charge_points", {cp}}});
  ASSERT_FALSE(log.is_null());
  ExpectClean(log["charge_points"][0]);
  run.Stop();
  ASSERT_TRUE(run.StateFile()["transactions"].begin().value()["uncontrolled"].get<bool>());
  EXPECT_FALSE(run.StateFile()["verified"].get<bool>());
  // Only the ignored profile may explain the reserve: both endpoints say they are connected,
  // and trust after verification is off, as by default (it would reserve an unverified charger
  // as well).
  const std::string state = run.state().string();
  std::ofstream(charger::CountersPath(state, 0)) << json{{"connected", true}, {"written_utc", charger::NowUtc()}}.dump();
  charger::ChargerState other;
  other.station = 1;
  other.charge_point_id = "CP2";
  charger::SaveChargerState(state, other);
  std::ofstream(charger::CountersPath(state, 1)) << json{{"connected", true}, {"written_utc", charger::NowUtc()}}.dump();
  const std::vector<std::string> sets = {"fleet.stations=2", "fleet.sessions_file=\"\""};
  std::vector<std::string> ocpp = sets;
  ocpp.push_back("chargers.source=ocpp");
  ocpp.push_back("chargers.reserve_unverified=false");
  const std::string config = SourceDir() + "/config/fleet.yaml";
  const FleetProcess fp = LoadFleetProcess(config, ocpp, kK, state);
  const FleetProcess plain = LoadFleetProcess(config, sets, kK, (run.dir() / "none").string());
  const FleetHorizon& h = fp.horizon;
  ASSERT_EQ(fp.sessions.size(), 1u);
  EXPECT_EQ(fp.sessions[0].arrival_slot, kK - 2);
  EXPECT_EQ(h.session_of_station[0], 0);  // plugged in, and
  const double rating = fp.station_specs[0].p_max_kw;
  for (int t = 0; t < h.problem.slots; ++t) {
    EXPECT_FALSE(h.problem.IsActive(0, t)) << t;  // planned nothing
    EXPECT_DOUBLE_EQ(h.problem.b[t], std::max(plain.horizon.problem.b[t] - rating, 0.0)) << t;
  }
}

TEST(ChargerProcess, AChargerIgnoringItsProfileIsReservedInTheNextHorizon16) { ExpectReserved("1.6", 31110); }
TEST(ChargerProcess, AChargerIgnoringItsProfileIsReservedInTheNextHorizon201) { ExpectReserved("2.0.1", 31111); }

// Trust after verification (chargers.reserve_unverified=true): a charger with an open
// transaction that has never held a limit is reserved like an ignoring one. Its station's plan
// is then 0, and a charger that obeys draws nothing under it while its EV still asks for
// energy: the endpoint marks it verified, and the next horizon plans for it with the whole P(t).
void ExpectVerified(const std::string& version, int port) {
  ChargerRun run("verify" + version, port);
  run.WriteConfig("  security_profile: 1\n");
  const int64_t t0 = kSlotZeroUtc + (kK - 2) * 900;
  const std::string state = run.state().string();
  charger::WriteCommit(charger::CommitPath(state, 0), {t0, 900, {0.0, 0.0, 0.0, 0.0}});  // a reserved plan
  ASSERT_TRUE(run.Start());
  json steps = {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"wait_profile", 10}}};
  for (int t = 300; t <= 900; t += 300) steps.push_back({{"meter", {{"t", t}, {"register_wh", 0}}}});
  const json log = run.Simulate({{"t0_utc", t0}, {"charge_points", {ChargePoint(version, steps)}}});
  ASSERT_FALSE(log.is_null());
  ExpectClean(log["charge_points"][0]);
  run.Stop();
  json file = run.StateFile();
  EXPECT_TRUE(file["verified"].get<bool>());
  EXPECT_FALSE(file["transactions"].begin().value()["uncontrolled"].get<bool>());
  EXPECT_EQ(run.Counters()["verified_by_meter"], 1);
  charger::ChargerState other;  // a second station, idle, so the fleet has a graph
  other.station = 1;
  other.charge_point_id = "CP2";
  charger::SaveChargerState(state, other);
  for (int i : {0, 1})
    std::ofstream(charger::CountersPath(state, i)) << json{{"connected", true}, {"written_utc", charger::NowUtc()}}.dump();
  const std::string config = SourceDir() + "/config/fleet.yaml";
  const std::vector<std::string> sets = {"fleet.stations=2", "fleet.sessions_file=\"\"", "chargers.source=ocpp",
                                         "chargers.reserve_unverified=true"};
  const auto horizon = [&] { return LoadFleetProcess(config, sets, kK, state).horizon; };
  const FleetHorizon trusted = horizon();
  file["verified"] = false;  // the same state before the meter told
  std::ofstream(charger::ChargerStatePath(state, 0)) << file.dump();
  const FleetHorizon untested = horizon();
  const double rating = LoadFleetProcess(config, sets, kK, state).station_specs[0].p_max_kw;
  int planned = 0;
  for (int t = 0; t < trusted.problem.slots; ++t) {
    planned += trusted.problem.IsActive(0, t);
    EXPECT_FALSE(untested.problem.IsActive(0, t)) << t;
    EXPECT_DOUBLE_EQ(untested.problem.b[t], std::max(trusted.problem.b[t] - rating, 0.0)) << t;
  }
  EXPECT_GT(planned, 0) << "the verified charger's EV should be planned for";
}

TEST(ChargerProcess, AChargerThatHoldsItsZeroPlanIsVerifiedAndThenPlanned16) { ExpectVerified("1.6", 31120); }
TEST(ChargerProcess, AChargerThatHoldsItsZeroPlanIsVerifiedAndThenPlanned201) { ExpectVerified("2.0.1", 31121); }

}  // namespace
}  // namespace pevsched::testing
