// Bad events are refused whole, named and counted; good ones kept; the last good version of a
// refused event stays in force (src/grid_signal/openadr_events.hpp).
#include "grid_signal/openadr_events.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "support/openadr_events.hpp"

namespace pevsched {
namespace {

using nlohmann::json;
using test::CapEvent;

EventRules Rules() {
  EventRules r;
  r.program_id = "p1";
  r.price_min_per_kwh = -1.0;
  r.price_max_per_kwh = 5.0;
  return r;
}

json Good() { return CapEvent("ok", "2023-06-05T12:00:00Z", "PT15M", {50}); }

// Each a copy of Good() broken in one way, with the words its refusal must contain.
std::vector<std::pair<json, std::string>> BadEvents() {
  std::vector<std::pair<json, std::string>> bad;
  json e = Good();
  e["id"] = "negative";
  e["intervals"][0]["payloads"][0]["values"][0] = -1.0;
  bad.push_back({e, "IMPORT_CAPACITY_LIMIT -1 kW"});
  e = Good();
  e["id"] = "nan";
  e["intervals"][0]["payloads"][0]["values"][0] = std::nan("");
  bad.push_back({e, "IMPORT_CAPACITY_LIMIT nan kW"});
  e = Good();
  e["id"] = "string";
  e["intervals"][0]["payloads"][0]["values"][0] = "NaN";
  bad.push_back({e, "values must be one number"});
  e = Good();
  e["id"] = "price";
  e["payloadDescriptors"].push_back(test::PriceDescriptor("EUR", "MWH"));
  e["intervals"][0]["payloads"].push_back(test::Payload("PRICE", 5001.0));  // 5.001 EUR/kWh
  bad.push_back({e, "PRICE 5.001 EUR/kWh"});
  e = Good();
  e["id"] = "currency";
  e["payloadDescriptors"].push_back(test::PriceDescriptor("USD"));
  e["intervals"][0]["payloads"].push_back(test::Payload("PRICE", 0.1));
  bad.push_back({e, "currency 'USD'"});
  e = Good();
  e["id"] = "type";
  e["payloadDescriptors"].push_back({{"payloadType", "SIMPLE"}});
  bad.push_back({e, "unknown payload type 'SIMPLE'"});
  e = Good();
  e["id"] = "type2";
  e["intervals"][0]["payloads"].push_back(test::Payload("SIMPLE", 1));
  bad.push_back({e, "unknown payload type 'SIMPLE'"});
  e = Good();
  e["id"] = "units";
  e["payloadDescriptors"][0]["units"] = "KVA";
  bad.push_back({e, "unknown units 'KVA'"});
  e = Good();
  e["id"] = "duration";
  e["intervalPeriod"]["duration"] = "PT15";
  bad.push_back({e, "intervalPeriod.duration: expected an ISO 8601 duration"});
  e = Good();
  e["id"] = "start";
  e["intervalPeriod"]["start"] = "yesterday";
  bad.push_back({e, "intervalPeriod.start"});
  e = Good();
  e["id"] = "no_period";
  e.erase("intervalPeriod");
  bad.push_back({e, "no start or duration"});
  e = Good();
  e["id"] = "no_descriptor";
  e.erase("payloadDescriptors");
  bad.push_back({e, "no payloadDescriptor"});
  return bad;
}

TEST(OpenAdrEvents, AGoodEventIsReadInKw) {
  json e = Good();
  e["payloadDescriptors"][0]["units"] = "MW";
  e["intervals"][0]["payloads"][0]["values"][0] = 0.05;
  const EventBatch batch = ReadEvents(json::array({e}), Rules());
  ASSERT_EQ(batch.events.size(), 1u);
  EXPECT_EQ(batch.events[0].id, "ok");
  EXPECT_DOUBLE_EQ(batch.events[0].intervals[0].cap_kw, 50.0);
  EXPECT_EQ(batch.events[0].intervals[0].end_s - batch.events[0].intervals[0].start_s, 900.0);
  EXPECT_TRUE(std::isnan(batch.events[0].intervals[0].price_per_kwh));
}

TEST(OpenAdrEvents, EachBadEventIsRefusedByNameWithItsReason) {
  json list = json::array({Good()});
  const auto bad = BadEvents();
  for (const auto& [event, words] : bad) list.push_back(event);
  list.push_back(CapEvent("other", "2023-06-05T12:00:00Z", "PT15M", {-5}, "p2"));  // another program: skipped
  const EventBatch batch = ReadEvents(list, Rules());
  ASSERT_EQ(batch.events.size(), 1u);
  EXPECT_EQ(batch.events[0].id, "ok");
  EXPECT_EQ(batch.other_programs, 1);
  ASSERT_EQ(batch.rejected.size(), bad.size());
  for (size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(batch.rejected[i].id, bad[i].first["id"].get<std::string>());
    EXPECT_NE(batch.rejected[i].why.find(bad[i].second), std::string::npos)
        << batch.rejected[i].id << ": " << batch.rejected[i].why;
  }
}

TEST(OpenAdrEvents, ARefusedEventKeepsItsLastGoodVersion) {
  const json a1 = CapEvent("A", "2023-06-05T12:00:00Z", "PT15M", {50});
  const json gone = CapEvent("gone", "2023-06-05T12:00:00Z", "PT15M", {10});
  json a2 = a1;
  a2["intervals"][0]["payloads"][0]["values"][0] = -50.0;
  const json b = CapEvent("B", "2023-06-05T13:00:00Z", "PT15M", {20});
  const EventBatch batch = ReadEvents(json::array({a2, b}), Rules());
  ASSERT_EQ(batch.rejected.size(), 1u);
  const std::vector<json> kept = MergeWithLastGood(batch, {a1, gone});
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], b);
  EXPECT_EQ(kept[1], a1);  // the VTN's bad A refused; "gone" is no longer listed
}

TEST(OpenAdrEvents, NotAnArrayRefusesEverything) {
  const EventBatch batch = ReadEvents(json::object(), Rules());
  EXPECT_TRUE(batch.events.empty());
  ASSERT_EQ(batch.rejected.size(), 1u);
  const EventBatch no_program = ReadEvents(json::array({json{{"id", "x"}}}), Rules());
  ASSERT_EQ(no_program.rejected.size(), 1u);
  EXPECT_EQ(no_program.rejected[0].why, "programID: expected a string");
}

}  // namespace
}  // namespace pevsched
