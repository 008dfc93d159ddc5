// pev-charger against the independent charge points of tools/ocpp/charge_point_sim.py (PyPI
// ocpp 2.1.0, which checks every message both ways against the official schemas): real
// processes on their own ports (docs/testing.md "Tests"). Expected values come from the
// simulator's own inputs (meter readings, ids it was given), never from the endpoint's code.
#include <gtest/gtest.h>

#include "charger/commit_file.hpp"
#include "charger_process.hpp"

namespace pevsched::testing {
namespace {

using nlohmann::json;
constexpr int64_t kT0 = 1798761600;  // 2027-01-01T00:00:00Z, the simulator's t = 0

json ChargePoint(const std::string& version, json steps) {
  return {{"id", "CP1"}, {"password", kPassword}, {"version", version}, {"steps", std::move(steps)}};
}

void WriteCommit(const ChargerRun& run, std::vector<double> x_kw) {
  charger::WriteCommit(charger::CommitPath(run.state().string(), 0), {kT0, 900, std::move(x_kw)});
}

// Nothing the library refused either way, and no step failed.
void ExpectClean(const json& cp) {
  EXPECT_TRUE(Events(cp, "failure").empty()) << cp.dump();
  EXPECT_TRUE(Events(cp, "error_out").empty()) << cp.dump();  // a server message off its schema
  EXPECT_TRUE(Events(cp, "timeout").empty()) << cp.dump();
}

// Index of the first event matching `pred` (events.size() if none).
template <class Pred>
size_t Find(const json& cp, Pred pred) {
  const auto& ev = cp.at("events");
  for (size_t i = 0; i < ev.size(); ++i)
    if (pred(ev[i])) return i;
  return ev.size();
}

void ExpectSequence(const std::string& version, int port) {
  ChargerRun run("seq" + version, port);
  run.WriteConfig("  security_profile: 1\n");
  WriteCommit(run, {7.36025, 7.36025, 3.3, 0.0, 11.0});
  // Declared before the EV plugs in: it applies to the next session (2.0.1's NotifyEVChargingNeeds
  // overrides it). A time without a zone is refused.
  EXPECT_EQ(run.Declare("--departure 2027-01-01T06:00:00 --energy-kwh 9"), 2);
  ASSERT_EQ(run.Declare("--departure 2027-01-01T06:00:00Z --energy-kwh 9"), 0);
  ASSERT_TRUE(run.Start());
  json steps = {"boot", {{"plug", {{"t", 0}, {"meter_wh", 12345}}}}, {{"wait_profile", 10}},
                {{"meter", {{"t", 600}, {"register_wh", 13.345}, {"unit", "kWh"}}}}};
  if (version == "2.0.1") steps.push_back({{"needs", {{"departure_t", 5 * 3600}, {"energy_wh", 18000}}}});
  steps.push_back({{"stop", {{"t", 1200}, {"meter_wh", 14000}}}});
  const json log = run.Simulate({{"t0_utc", kT0}, {"charge_points", {ChargePoint(version, steps)}}});
  ASSERT_FALSE(log.is_null());
  const json& cp = log["charge_points"][0];
  ExpectClean(cp);
  const auto profiles = Events(cp, "profile");
  ASSERT_GE(profiles.size(), 2u) << cp.dump();
  EXPECT_EQ(profiles[0]["purpose"], "TxDefaultProfile");  // the boot guard first
  // The TxProfile comes after the transaction started and names its id.
  const bool v16 = version == "1.6";
  const size_t started = Find(cp, [&](const json& e) {
    return e["dir"] == "out" && e["action"] == (v16 ? "StartTransaction" : "TransactionEvent");
  });
  const size_t tx_profile = Find(cp, [](const json& e) { return e["dir"] == "profile" && e["purpose"] == "TxProfile"; });
  ASSERT_LT(started, tx_profile) << cp.dump();
  const json& p = cp["events"][tx_profile];
  const json expected_id = v16 ? cp["events"][started]["response"]["transaction_id"] : json("tx-CP1-0");
  EXPECT_EQ(p["transaction_id"], expected_id);
  EXPECT_EQ(p["status"], "Accepted");
  EXPECT_EQ(p["periods"][0]["limit"], 7360.2);  // 7360.25 W rounded down to 0.1
  EXPECT_FALSE(Events(cp, "composite").empty());  // confirmed once
  run.Stop();
  const json state = run.StateFile();
  ASSERT_EQ(state["transactions"].size(), 1u);
  const json& t = state["transactions"].begin().value();
  EXPECT_DOUBLE_EQ(t["energy_wh"].get<double>(), 14000.0 - 12345.0);
  EXPECT_EQ(t["ended_utc"], kT0 + 1200);
  EXPECT_EQ(t["departure_utc"], kT0 + (v16 ? 6 : 5) * 3600);
  EXPECT_EQ(t["need_wh"], v16 ? 9000.0 : 18000.0);
  EXPECT_EQ(t["needs_source"], v16 ? "declared" : "charger");
  if (v16) {  // the TxProfile ends at the declared departure
    EXPECT_EQ(p["profile"]["valid_to"], "2027-01-01T06:00:00Z");
  }
}

TEST(ChargerProcess, Sequence16) { ExpectSequence("1.6", 31101); }
TEST(ChargerProcess, Sequence201) { ExpectSequence("2.0.1", 31102); }

TEST(ChargerProcess, MalformedFramesGetTheirCallErrorAndTheConnectionStays) {
  const int port = 31103;
  ChargerRun run("bad", port);
  run.WriteConfig("  security_profile: 1\n");
  ASSERT_TRUE(run.Start());
  const json steps = {"boot", {{"raw", "not json"}}, {{"raw", R"([2,"u1","NoSuchAction",{}])"}},
                      {{"raw", R"([2,"u2","Heartbeat",[1]])"}}, "heartbeat"};
  const json log = run.Simulate({{"charge_points", {ChargePoint("2.0.1", steps)}}});
  ASSERT_FALSE(log.is_null());
  const json& cp = log["charge_points"][0];
  ExpectClean(cp);
  const auto raw = Events(cp, "raw");
  ASSERT_EQ(raw.size(), 3u);
  // OCPP 2.0.1 Part 4 §4.2.3 / Table 8: not JSON -> RpcFrameworkError with id "-1"; unknown
  // action -> NotImplemented; a payload that is not an object -> TypeConstraintViolation.
  EXPECT_EQ(raw[0]["reply"][1], "-1");
  EXPECT_EQ(raw[0]["reply"][2], "RpcFrameworkError");
  EXPECT_EQ(raw[1]["reply"][1], "u1");
  EXPECT_EQ(raw[1]["reply"][2], "NotImplemented");
  EXPECT_EQ(raw[2]["reply"][2], "TypeConstraintViolation");
  // The heartbeat after them was answered: the connection stayed up.
  EXPECT_NE(Find(cp, [](const json& e) { return e["dir"] == "out" && e["action"] == "Heartbeat"; }), cp["events"].size());
  run.Stop();
  const json counters = run.Counters();
  EXPECT_EQ(counters["errors_sent"]["RpcFrameworkError"], 1);
  EXPECT_EQ(counters["errors_sent"]["NotImplemented"], 1);
  EXPECT_EQ(counters["errors_sent"]["TypeConstraintViolation"], 1);
}

TEST(ChargerProcess, AWrongCredentialOrIdIsRefusedAtTheUpgrade) {
  const int port = 31104;
  ChargerRun run("refuse", port);
  run.WriteConfig("  security_profile: 1\n");
  ASSERT_TRUE(run.Start());
  json wrong_password = ChargePoint("1.6", {"boot"});
  wrong_password["password"] = "another-password-of-20";
  json wrong_id = ChargePoint("2.0.1", {"boot"});
  wrong_id["path"] = "CP2";
  json no_password = ChargePoint("2.0.1", {"boot"});
  no_password["password"] = nullptr;
  const json log = run.Simulate({{"charge_points", {wrong_password, wrong_id, no_password}}});
  ASSERT_FALSE(log.is_null());
  const int expected[] = {401, 404, 401};
  for (int i = 0; i < 3; ++i) {
    const auto refused = Events(log["charge_points"][i], "refused");
    ASSERT_EQ(refused.size(), 1u) << log.dump();
    EXPECT_EQ(refused[0]["status"], expected[i]);
    EXPECT_TRUE(Events(log["charge_points"][i], "connected").empty());
  }
  run.Stop();
  EXPECT_EQ(run.Counters()["upgrades_refused"]["401"], 2);
  EXPECT_EQ(run.Counters()["upgrades_refused"]["404"], 1);
}

TEST(ChargerProcess, TlsWithATestCaAndProfileOneRefusedOffLoopback) {
  const int port = 31105;
  ChargerRun run("tls", port);
  run.MakeCertificates();
  // Profile 1 on a non-loopback address without the flag: a config error, exit 2.
  run.WriteConfig("  security_profile: 1\n  listen_address: 0.0.0.0\n");
  EXPECT_FALSE(run.Start());
  run.WriteConfig("  tls_cert_file: server.pem\n  tls_key_file: server.key\n");  // profile 2, the default
  ASSERT_TRUE(run.Start());
  WriteCommit(run, {3.0, 3.0});
  const json steps = {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"wait_profile", 10}}};
  const json log = run.Simulate({{"t0_utc", kT0}, {"charge_points", {ChargePoint("1.6", steps)}}}, true);
  ASSERT_FALSE(log.is_null());
  const json& cp = log["charge_points"][0];
  ExpectClean(cp);
  EXPECT_EQ(Events(cp, "connected").at(0)["subprotocol"], "ocpp1.6");
  EXPECT_EQ(Events(cp, "profile").size(), 2u);
  // Without the test CA the client refuses the server's certificate: no connection.
  const json untrusting = {{"t0_utc", kT0}, {"charge_points", {ChargePoint("2.0.1", {"boot"})}}};
  const json refused = run.Simulate(untrusting, true, false);
  ASSERT_FALSE(refused.is_null());
  ASSERT_EQ(Events(refused["charge_points"][0], "refused").size(), 1u) << refused.dump();
  EXPECT_TRUE(Events(refused["charge_points"][0], "connected").empty());
}

// A disconnect mid-transaction (profile resent on reconnect), then a SIGKILL of the endpoint and
// a restart on the same state: the charger reconnects, gets its
// TxProfile again without a new commit, replays its transaction start, and the session's energy
// is counted once.
void ExpectRecovery(const std::string& version, int port) {
  ChargerRun run("kill" + version, port);
  run.WriteConfig("  security_profile: 1\n");
  WriteCommit(run, {3.0, 3.0, 3.0, 3.0, 3.0, 3.0});
  ASSERT_TRUE(run.Start());
  const json plug = {{"plug", {{"t", 0}, {"meter_wh", 1000}}}};
  const json before = run.Simulate({{"t0_utc", kT0}, {"charge_points", {ChargePoint(version,
      {"boot", plug, {{"wait_profile", 10}}, {{"meter", {{"t", 600}, {"register_wh", 1500}}}}})}}});
  ASSERT_FALSE(before.is_null());
  ExpectClean(before["charge_points"][0]);
  const json first_profile = Events(before["charge_points"][0], "profile").at(1);
  const json id = first_profile["transaction_id"];
  // The charger's connection dropped (the simulator exited) and comes back: same profile again.
  const json back = run.Simulate({{"t0_utc", kT0}, {"charge_points", {ChargePoint(version,
      {{{"resume", {{"transaction_id", id}}}}, {{"wait_profile", 10}}})}}});
  ASSERT_FALSE(back.is_null());
  ExpectClean(back["charge_points"][0]);
  ASSERT_EQ(Events(back["charge_points"][0], "profile").size(), 2u) << back.dump();  // guard, TxProfile
  EXPECT_EQ(Events(back["charge_points"][0], "profile")[1]["profile"], first_profile["profile"]);
  run.Stop(SIGKILL);
  ASSERT_TRUE(run.Start());
  const json after = run.Simulate({{"t0_utc", kT0}, {"charge_points", {ChargePoint(version,
      {{{"resume", {{"transaction_id", id}}}}, "boot", {{"wait_profile", 10}}, plug,
       {{"meter", {{"t", 900}, {"register_wh", 1750}}}}, {{"stop", {{"t", 1200}, {"meter_wh", 2000}}}}})}}});
  ASSERT_FALSE(after.is_null());
  const json& cp = after["charge_points"][0];
  ExpectClean(cp);
  // Resent on reconnect, before any new commit: the same transaction and profile id.
  const size_t resent = Find(cp, [](const json& e) { return e["dir"] == "profile" && e["purpose"] == "TxProfile"; });
  ASSERT_LT(resent, cp["events"].size()) << cp.dump();
  EXPECT_EQ(cp["events"][resent]["transaction_id"], id);
  EXPECT_EQ(cp["events"][resent]["profile"], first_profile["profile"]);
  if (version == "1.6") {  // the replayed StartTransaction got its old id
    const size_t start = Find(cp, [](const json& e) { return e["dir"] == "out" && e["action"] == "StartTransaction"; });
    EXPECT_EQ(cp["events"][start]["response"]["transaction_id"], id);
  }
  run.Stop();
  const json state = run.StateFile();
  ASSERT_EQ(state["transactions"].size(), 1u) << state.dump();
  EXPECT_DOUBLE_EQ(state["transactions"].begin().value()["energy_wh"].get<double>(), 2000.0 - 1000.0);
}

TEST(ChargerProcess, DisconnectedThenKilledAndRestartedMidTransaction16) { ExpectRecovery("1.6", 31106); }
TEST(ChargerProcess, DisconnectedThenKilledAndRestartedMidTransaction201) { ExpectRecovery("2.0.1", 31107); }

TEST(ChargerProcess, AProfileTheChargerIgnoresIsFoundInItsMeter) {
  const int port = 31108;
  ChargerRun run("ignored", port);
  run.WriteConfig("  security_profile: 1\n");
  WriteCommit(run, {3.0, 3.0, 3.0, 3.0});
  ASSERT_TRUE(run.Start());
  json steps = {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"wait_profile", 10}}};
  for (int t = 300; t <= 1200; t += 300)  // it draws its full 11 kW under a 3 kW limit
    steps.push_back({{"meter", {{"t", t}, {"register_wh", 11000 * t / 3600}}}});
  json cp = ChargePoint("1.6", steps);
  cp["ignore_profiles"] = true;
  const json log = run.Simulate({{"t0_utc", kT0}, {"charge_points", {cp}}});
  ASSERT_FALSE(log.is_null());
  ExpectClean(log["charge_points"][0]);
  run.Stop();
  EXPECT_EQ(run.Counters()["ignored_profiles"], 1);
  EXPECT_TRUE(run.StateFile()["transactions"].begin().value()["uncontrolled"].get<bool>());
}

// An amps-only charger with two periods and stack level 1 at most: a profile in amps, cut to
// two periods, accepted; in watts it is Rejected once and not sent again.
TEST(ChargerProcess, AmpsOnlyFewPeriodsAndARejectionThatIsNotRetried) {
  const int port = 31109;
  const std::vector<double> x = {11.0, 7.0, 3.0, 3.0};
  for (const std::string unit : {"A", "W"}) {
    ChargerRun run("units" + unit, port);
    run.WriteConfig("  security_profile: 1\n  rate_unit: " + unit + "\n  max_periods: 2\n  stack_level: 1\n");
    WriteCommit(run, x);
    ASSERT_TRUE(run.Start());
    json cp = ChargePoint("2.0.1", {"boot", {{"plug", {{"t", 0}, {"meter_wh", 0}}}}, {{"sleep", 1.5}}, "heartbeat"});
    cp["units"] = {"A"};
    cp["max_periods"] = 2;
    cp["max_stack_level"] = 1;
    const json log = run.Simulate({{"t0_utc", kT0}, {"charge_points", {cp}}});
    ASSERT_FALSE(log.is_null());
    ExpectClean(log["charge_points"][0]);
    std::vector<json> tx;
    for (const json& p : Events(log["charge_points"][0], "profile"))
      if (p["purpose"] == "TxProfile") tx.push_back(p);
    ASSERT_EQ(tx.size(), 1u) << log.dump();  // once: never retried after Rejected
    run.Stop();
    if (unit == "W") {
      EXPECT_EQ(tx[0]["status"], "Rejected");
      EXPECT_EQ(run.Counters()["rejected"], 2);  // the boot guard in W too
      continue;
    }
    EXPECT_EQ(tx[0]["status"], "Accepted");
    ASSERT_EQ(tx[0]["periods"].size(), 2u);
    for (int i = 0; i < 2; ++i) {  // tenths of an amp: W * 10 / (230 V * 3), truncated
      const int64_t tenths = static_cast<int64_t>(x[i] * 1000) * 10 / 690;
      EXPECT_EQ(std::llround(tx[0]["periods"][i]["limit"].get<double>() * 10), tenths);
    }
  }
}

}  // namespace
}  // namespace pevsched::testing
