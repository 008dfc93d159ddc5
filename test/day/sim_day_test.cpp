// The receding-horizon day in process (sim/sim_day.hpp) on the shipped 40-station default
// fleet: what the stations applied, read back from the state files it leaves (the fleet's
// format) and checked against the scenario rows and P(t) computed here, not against the code's
// own bookkeeping.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "day/day_kpis.hpp"
#include "day/fleet_day.hpp"
#include "charging/state/charging.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/scenario/grid_power.hpp"
#include "charging/pev_test_util.hpp"
#include "support/scratch.hpp"
#include "sim/sim_day.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

FleetInputs Fleet(std::vector<std::string> sets = {}) {
  return LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), sets));
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The physical limits of every applied station-slot, from the scenario rows.
void ExpectPhysical(const FleetInputs& in, const DaySchedule& day) {
  const double per_kw = 0.95 * 0.25;
  std::vector<double> delivered(in.sessions.size(), 0.0);
  for (int t = 0; t < day.slots; ++t) {
    const int64_t k = day.first_slot + t;
    const double P = AvailablePowerKw(in.config.supply, in.data.house_loads, in.config.clock, k);
    double load = 0.0;
    for (int i = 0; i < day.stations; ++i) {
      const double p = day.power_kw(i, t);
      load += p;
      int plugged = -1;
      for (size_t s = 0; s < in.sessions.size(); ++s)
        if (in.sessions[s].station == i && in.sessions[s].arrival_slot <= k && k < in.sessions[s].departure_slot)
          plugged = static_cast<int>(s);
      if (plugged < 0) {
        EXPECT_EQ(p, 0.0) << "charging while unplugged: station " << i << " slot " << k;
        continue;
      }
      EXPECT_GE(p, 0.0);
      EXPECT_LE(p, std::min(11.0, in.sessions[plugged].max_power_kw) + 1e-12) << "station " << i << " slot " << k;
      delivered[plugged] += per_kw * p;
    }
    EXPECT_LE(load, std::max(P, 0.0) + 1e-9) << "over the feeder cap at slot " << k;
  }
  for (size_t s = 0; s < in.sessions.size(); ++s)
    EXPECT_LE(delivered[s], in.sessions[s].energy_kwh + 1e-9) << "session " << s << " got more than it asked for";
}

// With a 400 kW transformer nothing binds: every session that departs in the window and
// arrived inside it is filled to its request (the firm targets' promise).
TEST(SimDay, UncongestedEveningServesEverySessionInFull) {
  const FleetInputs in = Fleet({"grid.transformer_kw=400"});
  const int64_t k0 = 60, k1 = 83;
  const fs::path dir = testing::Scratch("sim_day_uncongested");
  const auto horizons = RunSimulatedDay(in, k0, k1, (dir / "state").string());
  ASSERT_EQ(horizons.size(), static_cast<size_t>(k1 - k0 + 1));
  for (const auto& h : horizons) EXPECT_LE(h.balance_error_rel, 1e-9) << "horizon " << h.horizon;
  const FleetDay day = LoadFleetDay((dir / "state").string(), in, k0, k1);
  EXPECT_EQ(day.slots_missing, 0);
  EXPECT_EQ(day.slots_from_fallback, 0);
  ExpectPhysical(in, day.schedule);
  const std::vector<double> got = day.schedule.DeliveredBySession(in.sessions.size());
  int checked = 0;
  for (size_t s = 0; s < in.sessions.size(); ++s) {
    const Session& x = in.sessions[s];
    if (x.arrival_slot < k0 || x.departure_slot > k1 + 1) continue;
    EXPECT_GE(got[s], 0.99 * x.energy_kwh) << "session " << s << " left short on an uncongested feeder";
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

// The congested evening peak: the committed and applied power never exceeds P(t), no EV
// charges outside its stay or above its limit or request, and the same inputs give the same
// state files byte for byte.
TEST(SimDay, CongestedEveningKeepsEveryLimitAndIsDeterministic) {
  const FleetInputs in = Fleet();
  const int64_t k0 = 64, k1 = 79;
  const fs::path a = testing::Scratch("sim_day_a"), b = testing::Scratch("sim_day_b");
  RunSimulatedDay(in, k0, k1, (a / "state").string());
  RunSimulatedDay(in, k0, k1, (b / "state").string());
  const FleetDay day = LoadFleetDay((a / "state").string(), in, k0, k1);
  ExpectPhysical(in, day.schedule);
  bool binding = false;
  for (int t = 0; t < day.schedule.slots; ++t) {
    const double P = AvailablePowerKw(in.config.supply, in.data.house_loads, in.config.clock, k0 + t);
    binding = binding || day.schedule.FleetPowerKw(t) > 0.98 * P;
  }
  EXPECT_TRUE(binding) << "the evening peak should reach the cap, or the cap check shows nothing";
  for (int i = 0; i < in.config.stations; ++i) {
    const std::string name = "station_" + std::to_string(i) + ".json";
    EXPECT_EQ(Slurp(a / "state" / name), Slurp(b / "state" / name)) << name;
  }
}

}  // namespace
}  // namespace pevsched
