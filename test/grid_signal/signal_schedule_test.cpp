// Events onto slots against schedules worked out by hand (src/grid_signal/signal_schedule.hpp):
// overlapping events take the tightest cap, events cut by the horizon or off the slot grid,
// prices by the longest overlap, the default cap, staleness and the safe cap.
#include "grid_signal/signal_schedule.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "support/openadr_events.hpp"

namespace pevsched {
namespace {

using nlohmann::json;
using test::CapEvent;
using test::kMidnightUtc;

EventRules Rules() {
  EventRules r;
  r.program_id = "p1";
  return r;
}

// 8 slots of 15 min from 2023-06-05T12:00Z.
std::vector<double> Slots() {
  std::vector<double> s;
  for (int t = 0; t < 8; ++t) s.push_back(kMidnightUtc + 12 * 3600 + t * 900);
  return s;
}

std::vector<SignalEvent> Events(const json& list) {
  const EventBatch batch = ReadEvents(list, Rules());
  EXPECT_TRUE(batch.rejected.empty()) << batch.rejected.front().id << ": " << batch.rejected.front().why;
  return batch.events;
}

json PriceEvent() {
  json e = {{"id", "P"}, {"programID", "p1"}, {"payloadDescriptors", {test::PriceDescriptor()}},
            {"intervals",
             {{{"id", 0},
               {"intervalPeriod", {{"start", "2023-06-05T12:00:00Z"}, {"duration", "PT20M"}}},
               {"payloads", {test::Payload("PRICE", 0.30)}}},
              {{"id", 1},
               {"intervalPeriod", {{"start", "2023-06-05T14:20:00+02:00"}, {"duration", "PT40M"}}},
               {"payloads", {test::Payload("PRICE", 0.10)}}}}}};
  return e;
}

// A: 12:30-13:00 50 kW, 13:00-13:30 40 kW. B: 12:45 45, 13:00 60, 13:15 20 (15 min each).
// C: 13:40-13:50 10 kW, off the slot grid (touches slots 6 and 7). D: 11:00-12:15 70 kW, cut by
// the horizon's start. Slot 1 (12:15-12:30) has no event.
json FourEvents() {
  return json::array({CapEvent("A", "2023-06-05T12:30:00Z", "PT30M", {50, 40}),
                      CapEvent("B", "2023-06-05T12:45:00Z", "PT15M", {45, 60, 20}),
                      CapEvent("C", "2023-06-05T13:40:00Z", "PT10M", {10}),
                      CapEvent("D", "2023-06-05T11:00:00Z", "PT1H15M", {70}), PriceEvent()});
}

SignalPolicy Policy() { return {100.0, 30.0, 300.0}; }

TEST(SignalSchedule, OverlappingAndCutEventsTakeTheTightestCap) {
  const double fetched = kMidnightUtc + 11 * 3600;
  const SlotSignal s = ExpandSignal(Events(FourEvents()), Policy(), Slots(), 900.0, fetched, fetched + 300.0);
  EXPECT_FALSE(s.stale);
  const std::vector<double> cap = {70, 100, 50, 45, 40, 20, 10, 10};
  const std::vector<std::string> event = {"D", "", "A", "B", "A", "B", "C", "C"};
  for (int t = 0; t < 8; ++t) {
    EXPECT_EQ(s.cap_kw[t], cap[t]) << "slot " << t;
    EXPECT_EQ(s.cap_event[t], event[t]) << "slot " << t;
    EXPECT_EQ(s.cap_source[t], t == 1 ? CapSource::kDefault : CapSource::kEvent) << "slot " << t;
  }
}

TEST(SignalSchedule, PricesByTheLongestOverlapElseNone) {
  const double fetched = kMidnightUtc + 11 * 3600;
  const SlotSignal s = ExpandSignal(Events(FourEvents()), Policy(), Slots(), 900.0, fetched, fetched);
  // 0.30 over 12:00-12:20, 0.10 over 12:20-13:00: slot 1 has 5 min of the first, 10 of the second.
  const std::vector<double> price = {0.30, 0.10, 0.10, 0.10};
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(s.price_per_kwh[t], price[t]) << "slot " << t;
    EXPECT_EQ(s.price_event[t], "P");
  }
  for (int t = 4; t < 8; ++t) EXPECT_TRUE(std::isnan(s.price_per_kwh[t])) << "slot " << t;
}

TEST(SignalSchedule, NoEventGivesTheDefaultCap) {
  const SlotSignal s = ExpandSignal({}, Policy(), Slots(), 900.0, kMidnightUtc, kMidnightUtc);
  for (int t = 0; t < 8; ++t) {
    EXPECT_EQ(s.cap_kw[t], 100.0);
    EXPECT_EQ(s.cap_source[t], CapSource::kDefault);
  }
}

TEST(SignalSchedule, StaleDataFallsBackToTheSafeCapAndDropsPrices) {
  const double fetched = kMidnightUtc + 11 * 3600;
  const std::vector<SignalEvent> events = Events(FourEvents());
  // At exactly the configured age the data still counts; one second later it is stale.
  EXPECT_FALSE(ExpandSignal(events, Policy(), Slots(), 900.0, fetched, fetched + 300.0).stale);
  const SlotSignal s = ExpandSignal(events, Policy(), Slots(), 900.0, fetched, fetched + 301.0);
  EXPECT_TRUE(s.stale);
  // min(safe 30, the cap the events gave): caps under 30 stay theirs.
  const std::vector<double> cap = {30, 30, 30, 30, 30, 20, 10, 10};
  for (int t = 0; t < 8; ++t) {
    EXPECT_EQ(s.cap_kw[t], cap[t]) << "slot " << t;
    EXPECT_EQ(s.cap_source[t], t < 5 ? CapSource::kSafe : CapSource::kEvent) << "slot " << t;
    EXPECT_TRUE(std::isnan(s.price_per_kwh[t])) << "slot " << t;
  }
  const SlotSignal never = ExpandSignal(events, Policy(), Slots(), 900.0, kNoValue, fetched);
  EXPECT_TRUE(never.stale);
  EXPECT_EQ(never.cap_kw[1], 30.0);
}

}  // namespace
}  // namespace pevsched
