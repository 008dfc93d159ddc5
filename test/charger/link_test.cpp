// The charge point link in process (src/charger/link.*): sequences, ids, replays, retries and
// the ignored-profile detector, driven with frames as a charger sends them.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "charger/link.hpp"

namespace pevsched::charger {
namespace {

using nlohmann::json;
constexpr int64_t kT0 = 1798761600;  // 2027-01-01T00:00:00Z

struct Fixture {
  explicit Fixture(ocpp::Version v) : link(v, config, &state, &counters, [this](const ChargerState&) { ++saves; }, [this] { return now; }) {
    config.max_periods = 24;
    config.safe_share_kw = 3.7;
  }
  json Send(const json& frame) {
    const auto out = link.OnFrame(frame.dump());
    return out.empty() ? json() : json::parse(out.front());
  }
  std::vector<json> Drain(const std::string& status = "Accepted") {  // our CALLs, each answered
    std::vector<json> calls;
    while (auto c = link.NextCall()) {
      calls.push_back(json::parse(*c));
      link.OnFrame(json::array({3, calls.back()[1], {{"status", status}}}).dump());
    }
    return calls;
  }
  OcppConfig config;
  ChargerState state;
  LinkCounters counters;
  int saves = 0;
  int64_t now = kT0;
  ChargePointLink link;
};

json Start16(int64_t at, int meter) {
  return json::array({2, "s1", "StartTransaction", {{"connectorId", 1}, {"idTag", "X"}, {"meterStart", meter},
                                                   {"timestamp", at == kT0 ? "2027-01-01T00:00:00Z" : "2027-01-01T00:15:00Z"}}});
}

// ocpp.meter_interval_s: at each connection, before anything else, the charger is told its
// meter sample interval (1.6 ChangeConfiguration MeterValueSampleInterval, 2.0.1 SetVariables
// SampledDataCtrlr.TxUpdatedInterval); accepted is counted, anything else is rejected and not
// retried. 0 (the default) sends nothing.
TEST(ChargerLink, TheMeterSampleIntervalIsSetAtEachConnection) {
  for (const auto version : {ocpp::Version::kOcpp16, ocpp::Version::kOcpp201}) {
    const bool v16 = version == ocpp::Version::kOcpp16;
    Fixture off(version);
    off.link.OnConnected();
    EXPECT_EQ(off.Drain().size(), 1u) << "only the TxDefaultProfile";
    for (const bool accepts : {true, false}) {
      Fixture f(version);
      f.config.meter_interval_s = 60;
      f.link.OnConnected();
      const auto first = json::parse(*f.link.NextCall());
      EXPECT_EQ(first[2], v16 ? "ChangeConfiguration" : "SetVariables");
      if (v16) {
        EXPECT_EQ(first[3], (json{{"key", "MeterValueSampleInterval"}, {"value", "60"}}));
      } else {
        EXPECT_EQ(first[3]["setVariableData"][0]["variable"]["name"], "TxUpdatedInterval");
        EXPECT_EQ(first[3]["setVariableData"][0]["component"]["name"], "SampledDataCtrlr");
        EXPECT_EQ(first[3]["setVariableData"][0]["attributeValue"], "60");
      }
      const std::string status = accepts ? "Accepted" : "Rejected";
      const json answer = v16 ? json{{"status", status}}
                              : json{{"setVariableResult", {{{"attributeStatus", status}, {"component", {{"name", "SampledDataCtrlr"}}},
                                                              {"variable", {{"name", "TxUpdatedInterval"}}}}}}};
      f.link.OnFrame(json::array({3, first[1], answer}).dump());
      EXPECT_EQ(f.counters.meter_interval_set, accepts ? 1 : 0);
      EXPECT_EQ(f.counters.rejected, accepts ? 0 : 1);
      const auto rest = f.Drain();
      ASSERT_EQ(rest.size(), 1u) << "then the TxDefaultProfile; a rejection is not retried";
      EXPECT_EQ(rest[0][2], "SetChargingProfile");
    }
  }
}

TEST(ChargerLink, NoTxProfileBeforeTheTransactionIdThenOneForIt) {
  Fixture f(ocpp::Version::kOcpp16);
  f.link.OnConnected();
  f.link.OnCommit({kT0, 900, {7.0, 7.0, 3.0}});
  const auto boot = f.Drain();
  ASSERT_EQ(boot.size(), 1u);  // only the TxDefaultProfile: no transaction yet
  EXPECT_EQ(boot[0][3]["csChargingProfiles"]["chargingProfilePurpose"], "TxDefaultProfile");
  const json answer = f.Send(Start16(kT0, 5000));
  ASSERT_EQ(answer[0], 3);
  const int64_t id = answer[2]["transactionId"];
  const auto calls = f.Drain();
  ASSERT_EQ(calls.size(), 2u);  // the TxProfile, then one GetCompositeSchedule to confirm it
  EXPECT_EQ(calls[0][2], "SetChargingProfile");
  EXPECT_EQ(calls[0][3]["csChargingProfiles"]["transactionId"], id);
  EXPECT_EQ(calls[1][2], "GetCompositeSchedule");
  EXPECT_EQ(f.counters.profiles_accepted, 1);
}

TEST(ChargerLink, AReplayedStartTransactionGetsItsIdAgainAndEnergyIsNotDoubled) {
  Fixture f(ocpp::Version::kOcpp16);
  const int64_t first = f.Send(Start16(kT0, 5000))[2]["transactionId"];
  EXPECT_EQ(f.Send(Start16(kT0, 5000))[2]["transactionId"], first);
  EXPECT_EQ(f.state.transactions.size(), 1u);
  f.Send(json::array({2, "m", "MeterValues", {{"connectorId", 1}, {"transactionId", first}, {"meterValue",
      {{{"timestamp", "2027-01-01T00:10:00Z"}, {"sampledValue", {{{"value", "6.5"}, {"unit", "kWh"}}}}}}}}}));
  EXPECT_DOUBLE_EQ(f.state.transactions.at(std::to_string(first)).EnergyWh(), 6500.0 - 5000.0);
  // An older reading (a replay from the charger's cache) changes nothing.
  f.Send(json::array({2, "m2", "MeterValues", {{"connectorId", 1}, {"transactionId", first}, {"meterValue",
      {{{"timestamp", "2027-01-01T00:05:00Z"}, {"sampledValue", {{{"value", "5800"}}}}}}}}}));
  EXPECT_DOUBLE_EQ(f.state.transactions.at(std::to_string(first)).EnergyWh(), 1500.0);
}

TEST(ChargerLink, ATimedOutCallIsResentWithItsIdARejectedOneIsNot) {
  Fixture f(ocpp::Version::kOcpp201);
  f.link.OnConnected();
  const auto call = f.link.NextCall();
  ASSERT_TRUE(call);
  EXPECT_EQ(f.link.RetryCall(), call);  // same frame, same uniqueId
  f.link.OnFrame(json::array({3, json::parse(*call)[1], {{"status", "Rejected"}}}).dump());
  EXPECT_FALSE(f.link.CallOutstanding());
  EXPECT_FALSE(f.link.NextCall());  // nothing queued again
  EXPECT_EQ(f.counters.rejected, 1);
  EXPECT_EQ(f.counters.retries, 1);
}

TEST(ChargerLink, BadPayloadsGetTheirCallErrorAndTheLinkGoesOn) {
  for (auto v : {ocpp::Version::kOcpp16, ocpp::Version::kOcpp201}) {
    Fixture f(v);
    const bool v16 = v == ocpp::Version::kOcpp16;
    const json missing = v16 ? json::array({2, "a", "StartTransaction", {{"idTag", "X"}}})  // no connectorId
                             : json::array({2, "a", "TransactionEvent", {{"seqNo", 0}}});  // no eventType
    EXPECT_EQ(f.Send(missing)[2], v16 ? "OccurenceConstraintViolation" : "OccurrenceConstraintViolation");
    // 1.6 has no TransactionEvent, 2.0.1 no StartTransaction: the framing layer's NotImplemented.
    EXPECT_EQ(f.Send(json::array({2, "e", v16 ? "TransactionEvent" : "StartTransaction", json::object()}))[2],
              "NotImplemented");
    EXPECT_EQ(f.Send(json::array({2, "b", "Heartbeat", json::object()}))[0], 3);
    EXPECT_EQ(f.Send(json::array({2, "c", "Reset", json::object()}))[2], "NotSupported");  // known, not ours
    EXPECT_EQ(f.Send(json::array({2, "d", "Bogus", json::object()}))[2], "NotImplemented");
    EXPECT_EQ(f.counters.calls_answered, 1);
  }
}

TEST(ChargerLink, TransactionEventsCarryTheSessionIn201) {
  Fixture f(ocpp::Version::kOcpp201);
  auto mv = [](const char* at, double kwh, const char* context) {
    return json::array({{{"timestamp", at}, {"sampledValue", {{{"value", kwh}, {"context", context},
                                                               {"unitOfMeasure", {{"unit", "kWh"}}}}}}}});
  };
  f.Send(json::array({2, "1", "TransactionEvent", {{"eventType", "Started"}, {"timestamp", "2027-01-01T00:00:00Z"},
      {"triggerReason", "CablePluggedIn"}, {"seqNo", 0}, {"transactionInfo", {{"transactionId", "T-9"}}},
      {"evse", {{"id", 1}}}, {"meterValue", mv("2027-01-01T00:00:00Z", 100.0, "Transaction.Begin")}}}));
  f.Send(json::array({2, "2", "NotifyEVChargingNeeds", {{"evseId", 1}, {"chargingNeeds",
      {{"requestedEnergyTransfer", "AC_three_phase"}, {"departureTime", "2027-01-01T07:30:00Z"},
       {"acChargingParameters", {{"energyAmount", 18000}, {"evMinCurrent", 6}, {"evMaxCurrent", 16}, {"evMaxVoltage", 400}}}}}}}));
  f.Send(json::array({2, "3", "TransactionEvent", {{"eventType", "Ended"}, {"timestamp", "2027-01-01T02:00:00Z"},
      {"triggerReason", "EVDeparted"}, {"seqNo", 1}, {"transactionInfo", {{"transactionId", "T-9"}}},
      {"meterValue", mv("2027-01-01T02:00:00Z", 112.5, "Transaction.End")}}}));
  const Transaction& t = f.state.transactions.at("T-9");
  EXPECT_DOUBLE_EQ(t.EnergyWh(), 12500.0);
  EXPECT_EQ(t.departure_utc, kT0 + 7 * 3600 + 1800);
  EXPECT_EQ(t.need_wh, 18000.0);
  EXPECT_EQ(t.needs_source, "charger");
  EXPECT_EQ(t.ended_utc, kT0 + 2 * 3600);
}

// Meter readings every 5 minutes of a 1.6 transaction drawing kw_by_5min in turn, from
// *minute on (the register, from *wh on, carried across calls).
void Meter(Fixture& f, int64_t id, const std::vector<double>& kw_by_5min, double* wh, int* minute) {
  for (const double kw : kw_by_5min) {
    *wh += kw * 1000.0 * 5.0 / 60.0;
    *minute += 5;
    char at[32];
    std::snprintf(at, sizeof at, "2027-01-01T%02d:%02d:00Z", *minute / 60, *minute % 60);
    std::string id_text = "m";  // built in two steps: GCC 12 warns (-Wrestrict) on "m" + to_string
    id_text += std::to_string(*minute);
    f.Send(json::array({2, id_text, "MeterValues", {{"connectorId", 1}, {"transactionId", id},
        {"meterValue", {{{"timestamp", at}, {"sampledValue", {{{"value", std::to_string(static_cast<int64_t>(*wh))}}}}}}}}}));
  }
}

// One interval over the limit (plus 5 %, 0.1 kW and 1 Wh) marks the charger: the first reading
// that can tell does; a charger that obeys, or draws within the tolerance, is never marked.
TEST(ChargerLink, MeteredPowerAboveTheLimitMarksTheChargerUncontrolledAtTheFirstReading) {
  for (const double kw : {3.0, 3.2, 11.0}) {
    Fixture f(ocpp::Version::kOcpp16);
    const int64_t id = f.Send(Start16(kT0, 0))[2]["transactionId"];
    f.link.OnCommit({kT0, 900, {3.0, 3.0, 3.0, 3.0}});
    const Transaction& t = f.state.transactions.at(std::to_string(id));
    double wh = 0;
    int minute = 0;
    Meter(f, id, {kw}, &wh, &minute);
    const bool ignores = kw > 3.0 * 1.05 + 0.1 + 3.6 / 300;
    EXPECT_EQ(t.uncontrolled, ignores) << kw << " kW, after one reading";
    Meter(f, id, std::vector<double>(10, kw), &wh, &minute);
    EXPECT_EQ(t.uncontrolled, ignores) << kw;
    EXPECT_EQ(f.counters.ignored_profiles, ignores ? 1 : 0) << "once per transaction";
  }
}

// A commit reaches the charger after its slot began (the negotiation runs after the boundary):
// in that first slot the previous commit's limit (11 kW) may still be in force, so one interval
// at it is no clear sign; a second in a row is. An interval over both limits is clear at once.
TEST(ChargerLink, TheOldLimitMayHoldUntilTheNewProfileArrives) {
  for (const double in_slot_1 : {3.0, 11.0, 14.0}) {
    Fixture f(ocpp::Version::kOcpp16);
    const int64_t id = f.Send(Start16(kT0, 0))[2]["transactionId"];
    f.link.OnCommit({kT0, 900, {11.0, 11.0, 11.0}});
    f.link.OnCommit({kT0 + 900, 900, {3.0, 3.0}});
    const Transaction& t = f.state.transactions.at(std::to_string(id));
    double wh = 0;
    int minute = 0;
    Meter(f, id, {11.0, 11.0, 11.0}, &wh, &minute);  // slot 0: the previous commit's 11 kW
    EXPECT_FALSE(t.uncontrolled);
    Meter(f, id, {in_slot_1}, &wh, &minute);  // the first interval of slot 1, under the new 3 kW
    EXPECT_EQ(t.uncontrolled, in_slot_1 > 11.0 * 1.05 + 0.1 + 0.012) << in_slot_1 << " kW: over both limits";
    Meter(f, id, {in_slot_1}, &wh, &minute);  // the second
    EXPECT_EQ(t.uncontrolled, in_slot_1 > 3.0 * 1.05 + 0.1 + 0.012) << in_slot_1 << " kW: twice over the new limit";
    EXPECT_EQ(f.counters.ignored_profiles, in_slot_1 > 3.3 ? 1 : 0);
  }
}

// Trust after verification: under a zero limit (a reserved charger's plan), an EV still asking
// for energy that draws nothing shows the charger holds its limits (ChargerState::verified, once
// counted). Drawing at 1 kW, or an EV that already has what it asked for, proves nothing; a
// charger marked uncontrolled later loses the trust.
TEST(ChargerLink, AChargerThatHoldsAZeroLimitIsVerifiedAndLosesItWhenItIgnoresOne) {
  struct Case { double kw; double need_wh; bool verified; };
  for (const Case c : {Case{0.0, 20000, true}, Case{1.0, 20000, false}, Case{0.0, 50, false}}) {
    Fixture f(ocpp::Version::kOcpp16);
    const int64_t id = f.Send(Start16(kT0, 0))[2]["transactionId"];
    Transaction& t = f.state.transactions.at(std::to_string(id));
    t.need_wh = c.need_wh;
    f.link.OnCommit({kT0, 900, {0.0, 0.0, 3.0, 3.0}});
    double wh = 0;
    int minute = 0;
    Meter(f, id, {c.kw, c.kw}, &wh, &minute);
    EXPECT_EQ(f.state.verified, c.verified) << c.kw << " kW, " << c.need_wh << " Wh asked";
    EXPECT_EQ(f.counters.verified_by_meter, c.verified ? 1 : 0);
    if (!c.verified) continue;
    Meter(f, id, {0.0, 0.0, 0.0, 0.0, 11.0, 11.0}, &wh, &minute);  // slot 2: 11 kW under 3 kW
    EXPECT_TRUE(t.uncontrolled);
    EXPECT_FALSE(f.state.verified) << "an ignored profile withdraws the trust";
    EXPECT_EQ(f.counters.verified_by_meter, 1);
  }
}

}  // namespace
}  // namespace pevsched::charger
