// The sessions' phases one at a time (src/fleet/grid_phases.hpp, station_phases.hpp), each on an
// InProcessHub against peers scripted in the test, and FleetPublisher's stamps and numbering as
// a receiver reads them.
#include <atomic>
#include <fstream>
#include <regex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "protocol/signal_record.hpp"

#include "fleet/fleet_publisher.hpp"
#include "fleet/grid_phases.hpp"
#include "fleet/grid_summary.hpp"
#include "protocol/problem_messages.hpp"
#include "fleet/station_phases.hpp"
#include "support/in_process_fleet.hpp"

namespace pevsched::in_process_test {
namespace {

// Everything one endpoint hears on `channel`, decoded.
template <class M>
struct Heard {
  std::vector<M> messages;
  Heard(InProcessBus& bus, const std::string& channel) {
    bus.Subscribe("^" + channel + "$", [this](const ReceivedMessage& m) {
      M msg;
      if (Decode(m, &msg)) messages.push_back(msg);
    });
  }
};

FleetProcess FourStations(const fs::path& dir, int startup_ms) {
  FleetProcess fp = LoadFleet({"fleet.stations=4", "fleet.sessions_file=\"\"", "termination.max_iterations=5"},
                              dir / "state");
  fp.negotiation.startup_timeout_ms = startup_ms;
  return fp;
}

// Stations `answering` publish their problem whenever they hear an announcement, until `stop`.
std::thread ScriptedStations(const FleetProcess& fp, InProcessBus& bus, std::vector<int> answering,
                             const std::atomic<bool>& stop) {
  return std::thread([&fp, &bus, answering, &stop] {
    std::vector<FleetPublisher> publishers;
    for (int i : answering) publishers.emplace_back(bus, fp.horizon.fleet_id, fp.horizon.horizon_id, i);
    bool heard = false;
    bus.Subscribe("^" + fp.channels.horizon + "$", [&](const ReceivedMessage&) { heard = true; });
    while (!stop) {
      bus.Handle(10);
      if (!heard) continue;
      for (size_t a = 0; a < answering.size(); ++a) {
        pev::agent_problem_t p = AgentProblemMessage(fp.horizon.problem, fp.horizon.x0, answering[a]);
        publishers[a].Publish(fp.channels.problem, &p, 0);
      }
      heard = false;
    }
  });
}

// AnnounceHorizon admits exactly the stations that answered, and tells everyone so (start = 1).
TEST(GridPhases, AnnounceHorizonStartsWithExactlyTheStationsThatAnswered) {
  const fs::path dir = Scratch("phase_announce");
  const FleetProcess fp = FourStations(dir, 1500);
  InProcessHub hub;
  auto grid_bus = hub.Connect(), stations_bus = hub.Connect(), listener = hub.Connect();
  Heard<pev::horizon_t> heard(*listener, fp.channels.horizon);
  std::atomic<bool> stop{false};
  std::thread stations = ScriptedStations(fp, *stations_bus, {0, 2}, stop);
  GridContext g(fp, *grid_bus);
  const std::optional<pev::horizon_t> start = AnnounceHorizon(g);
  stop = true;
  stations.join();
  while (listener->Handle(0) > 0) {
  }
  ASSERT_TRUE(start.has_value());
  EXPECT_EQ(start->start, 1);
  EXPECT_EQ(start->present, (std::vector<int8_t>{1, 0, 1, 0}));
  EXPECT_EQ(Participants(*start), (std::vector<int8_t>{1, 0, 1, 0, 1}));
  ASSERT_FALSE(heard.messages.empty());
  const pev::horizon_t& last = heard.messages.back();
  EXPECT_EQ(last.start, 1);
  EXPECT_EQ(last.present, start->present);
  EXPECT_EQ(last.header.sender_id, fp.horizon.stations);
}

// Nobody answers: no start is ever published, and the phase says so.
TEST(GridPhases, AnnounceHorizonWithoutStationsNeverStarts) {
  const fs::path dir = Scratch("phase_nobody");
  const FleetProcess fp = FourStations(dir, 300);
  InProcessHub hub;
  auto grid_bus = hub.Connect(), listener = hub.Connect();
  Heard<pev::horizon_t> heard(*listener, fp.channels.horizon);
  GridContext g(fp, *grid_bus);
  EXPECT_FALSE(AnnounceHorizon(g).has_value());
  while (listener->Handle(0) > 0) {
  }
  ASSERT_FALSE(heard.messages.empty());  // it did announce
  for (const pev::horizon_t& a : heard.messages) EXPECT_EQ(a.start, 0);
}

// A station hears a start from a grid on another config, or one that left it out: Admission
// refuses with the documented codes (docs/fleet.md: 2 bad input, 3 the horizon never started).
TEST(StationPhases, AwaitStartThenAdmissionRefusesAnotherConfigOrAnOmission) {
  const fs::path dir = Scratch("phase_admission");
  FleetProcess fp = FourStations(dir, 2000);
  InProcessHub hub;
  auto grid_bus = hub.Connect(), station_bus = hub.Connect();
  StationContext s(fp, *station_bus, 1);
  FleetPublisher grid(*grid_bus, fp.horizon.fleet_id, fp.horizon.horizon_id, fp.horizon.stations);
  pev::horizon_t start{};
  start.slots = fp.horizon.problem.slots;
  start.available_kw.assign(start.slots, 100.0);
  start.stations = fp.horizon.stations;
  start.config_hash = static_cast<int64_t>(fp.horizon.config_hash);
  start.start = 1;
  start.present = {1, 1, 0, 1};
  SetSignalRecord({}, &start);  // grid.signals: file
  grid.Publish(fp.channels.horizon, &start, 0);
  const std::optional<pev::horizon_t> heard = AwaitStart(s);
  ASSERT_TRUE(heard.has_value());
  EXPECT_EQ(Admission(s, *heard), ServiceExit::kOk);
  pev::horizon_t omitted = *heard;
  omitted.present[1] = 0;
  EXPECT_EQ(Admission(s, omitted), ServiceExit::kNoHorizon);
  pev::horizon_t other = *heard;
  other.config_hash ^= 1;
  EXPECT_EQ(Admission(s, other), ServiceExit::kBadInput);
}

// Every copy and repeat gets the next number of its own channel, with the header stamped for the
// iteration asked: what the receiver's loss estimate (gaps per sender and channel) and its
// repeat/duplicate split rely on. A receiving inbox sees no loss and counts no duplicate.
TEST(FleetPublisher, NumbersEveryCopyOnItsOwnChannelAndStampsTheHeader) {
  const fs::path dir = Scratch("publisher");
  const FleetProcess fp = FourStations(dir, 1000);
  InProcessHub hub;
  auto out = hub.Connect(), in = hub.Connect(), raw = hub.Connect();
  Heard<pev::allocation_t> allocations(*raw, fp.channels.allocation);
  Heard<pev::plan_t> plans(*raw, fp.channels.plan);
  FleetPublisher p(*out, fp.horizon.fleet_id, fp.horizon.horizon_id, fp.horizon.stations);
  pev::allocation_t a{};
  a.slots = fp.horizon.problem.slots;
  a.x.assign(a.slots, 0.0);
  PlanResult zero;
  zero.x = AgentMatrix::Zero(fp.horizon.stations + 1, a.slots);
  pev::plan_t plan = PlanMessage(fp.horizon, zero);
  p.Publish(fp.channels.allocation, &a, 7, 3);
  p.Publish(fp.channels.plan, &plan, 9);
  p.Repeat(fp.channels.allocation, a, 2);
  p.Publish(fp.channels.plan, &plan, 10, 2);
  while (raw->Handle(0) > 0) {
  }
  ASSERT_EQ(allocations.messages.size(), 5u);
  ASSERT_EQ(plans.messages.size(), 3u);
  for (size_t c = 0; c < allocations.messages.size(); ++c) {
    const pev::header_t& hd = allocations.messages[c].header;
    EXPECT_EQ(hd.seq, static_cast<int64_t>(c));
    EXPECT_EQ(hd.iteration, 7);  // a repeat keeps its iteration
    EXPECT_EQ(hd.sender_id, fp.horizon.stations);
    EXPECT_EQ(hd.fleet_id, fp.horizon.fleet_id);
    EXPECT_EQ(hd.horizon_id, fp.horizon.horizon_id);
  }
  const std::vector<int64_t> plan_seqs = {plans.messages[0].header.seq, plans.messages[1].header.seq,
                                          plans.messages[2].header.seq};
  EXPECT_EQ(plan_seqs, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(plans.messages[0].header.iteration, 9);
  EXPECT_EQ(plans.messages[2].header.iteration, 10);
  EXPECT_EQ(p.Sent(fp.channels.allocation), 5);
  EXPECT_EQ(p.Sent(fp.channels.gradient), 0);
}

// summary.json's keys that tools/run_horizon.sh takes from grid.json (grid.get("...")) are all in
// GridSummary::ToJson, read from the script itself, so the struct cannot drop one unnoticed.
TEST(GridSummary, ToJsonHoldsEveryKeyTheLauncherReads) {
  std::ifstream in(SourceDir() + "/tools/run_horizon.sh");
  const std::string script((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::set<std::string> read;
  const std::regex key(R"(grid\.get\(["']([a-z_]+)["']\))");
  for (auto it = std::sregex_iterator(script.begin(), script.end(), key); it != std::sregex_iterator(); ++it)
    read.insert((*it)[1]);
  ASSERT_GE(read.size(), 15u) << "the launcher's reads were not found";
  GridSummary s;
  s.benchmark = BenchmarkFigures{};
  s.iterations_per_s = 1.0;
  const nlohmann::json j = s.ToJson();
  for (const std::string& k : read) EXPECT_TRUE(j.contains(k)) << k;
}

}  // namespace
}  // namespace pevsched::in_process_test

namespace pevsched::in_process_test {
namespace {

// A plan leaving out many stations still reaches them: its reason is cut to what the receive
// screen accepts (at n = 200 a reason listing 132 missing stations was ~10 KB, and every station
// dropped the committed plan as out_of_range and exited 4).
TEST(GridPhases, APlanWithALongReasonStillPassesEveryReceiversScreen) {
  const fs::path dir = Scratch("phase_long_reason");
  const FleetProcess fp = FourStations(dir, 1000);
  InProcessHub hub;
  auto grid_bus = hub.Connect(), station_bus = hub.Connect();
  FleetInbox inbox(*station_bus, fp.channels, InboxFor(fp.horizon, 0), fp.negotiation);
  FleetPublisher grid(*grid_bus, fp.horizon.fleet_id, fp.horizon.horizon_id, fp.horizon.stations);
  PlanResult plan;
  plan.x = AgentMatrix::Zero(fp.horizon.stations + 1, fp.horizon.problem.slots);
  plan.committed = true;
  for (int i = 0; i < 200; ++i) plan.reason += "station " + std::to_string(i) + " sent no final allocation; ";
  ASSERT_GT(plan.reason.size(), kMaxTextBytes);
  pev::plan_t msg = PlanMessage(fp.horizon, plan);
  EXPECT_LE(msg.reason.size(), kMaxTextBytes);
  EXPECT_EQ(msg.reason.substr(0, 40), plan.reason.substr(0, 40));
  grid.Publish(fp.channels.plan, &msg, 5);
  while (station_bus->Handle(0) > 0) {
  }
  ASSERT_TRUE(inbox.Plan().has_value()) << "out_of_range drops: " << inbox.drops().ToMap(true)["out_of_range"];
  EXPECT_EQ(inbox.Plan()->committed, pev::plan_t::COMMITTED);
}

}  // namespace
}  // namespace pevsched::in_process_test
