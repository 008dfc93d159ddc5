// The fleet config reader: config/fleet.yaml as shipped, strictness (unknown keys, bad values
// name file, line and key), defaults, overrides and the config hash.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <tuple>
#include <sstream>

#include "config/config_error.hpp"
#include "charging/config/fleet_config.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

TEST(FleetConfig, ShippedFleetYaml) {
  const FleetConfig c = LoadFleetConfig(testing::FleetYaml(), {});
  EXPECT_EQ(c.stations, 40);
  EXPECT_EQ(c.slots, 96);
  EXPECT_EQ(c.graph.topology, Topology::kErdosRenyi);
  EXPECT_DOUBLE_EQ(c.graph.p, 0.2);
  EXPECT_EQ(c.graph.nodes, 40);
  EXPECT_EQ(c.dynamics.kind, DynamicsKind::kAdaptiveSign);
  EXPECT_DOUBLE_EQ(c.dynamics.step_shrink, 0.8);
  EXPECT_EQ(c.dynamics.mode, Accounting::kEdge);
  EXPECT_EQ(c.noise.kind, NoiseKind::kGaussian);
  EXPECT_DOUBLE_EQ(c.noise.std, 0.01);
  EXPECT_EQ(c.grid.mode, GridMode::kCapacity);
  EXPECT_EQ(c.station_penalty.kind, PenaltyKind::kExact);
  EXPECT_TRUE(c.grid.exact_cap);
  ASSERT_EQ(c.station_specs.size(), 40u);
  // The tariff list is cycled over the stations.
  EXPECT_EQ(c.station_specs[0].tariff, "nl_day_ahead");
  EXPECT_EQ(c.station_specs[1].tariff, "sce_tou_ev_4");
  EXPECT_EQ(c.station_specs[5].tariff, "sce_tou_ev_4");
  EXPECT_TRUE(std::filesystem::exists(c.sessions_file)) << c.sessions_file;
  EXPECT_TRUE(std::filesystem::exists(c.data.Path(c.data.day_ahead)));
  EXPECT_EQ(c.config_hash, Fnv1a64(testing::ReadText(testing::FleetYaml())));
  EXPECT_EQ(c.lcm.url, "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(c.lcm.channel_prefix, "PEV_");
  std::string error;
  EXPECT_TRUE(c.IsValid(&error)) << error;
}

TEST(FleetConfig, Fnv1aTestVectors) {
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(FleetConfig, OverridesChangeValuesNotTheFileHash) {
  const FleetConfig a = LoadFleetConfig(testing::FleetYaml(), {});
  const FleetConfig b = LoadFleetConfig(testing::FleetYaml(), {"fleet.horizon=10", "dynamics.dt=0.02"});
  EXPECT_EQ(b.horizon, 10);
  EXPECT_DOUBLE_EQ(b.dynamics.dt, 0.02);
  EXPECT_EQ(a.config_hash, b.config_hash);
}

TEST(FleetConfig, RandomRegularByOverride) {
  const FleetConfig c =
      LoadFleetConfig(testing::FleetYaml(), {"network.topology=random_regular", "network.degree=6"});
  EXPECT_EQ(c.graph.topology, Topology::kRandomRegular);
  EXPECT_EQ(c.graph.degree, 6);
  EXPECT_EQ(c.graph.nodes, 40);
}

// `network.topology: auto` in the shipped fleet.yaml: the default 40 stations draw exactly the
// Erdős–Rényi p = 0.2 graph every recorded figure was measured on; past 100 stations every
// station has exactly `degree` (8) neighbours and the graph is connected, both counted here from
// the edge list.
Graph DrawnGraph(const std::vector<std::string>& sets) {
  const FleetConfig c = LoadFleetConfig(testing::FleetYaml(), sets);
  Graph g;
  std::string error;
  EXPECT_TRUE(MakeGraph(c.graph, &g, &error)) << error;
  return g;
}

TEST(FleetConfig, AutoTopologyKeepsTheDefaultFleetsGraphAndBoundsTheDegreeAbove100) {
  const Graph auto40 = DrawnGraph({});
  const Graph er40 = DrawnGraph({"network.topology=erdos_renyi"});
  ASSERT_EQ(auto40.edges.size(), er40.edges.size());
  for (size_t e = 0; e < er40.edges.size(); ++e)
    EXPECT_TRUE(auto40.edges[e].i == er40.edges[e].i && auto40.edges[e].j == er40.edges[e].j) << e;
  const auto s100 = LoadFleetConfig(testing::FleetYaml(), {"fleet.stations=100", "fleet.sessions_file=\"\""});
  EXPECT_EQ(s100.graph.topology, Topology::kErdosRenyi);
  // Above 100 nodes a p that keeps G(n, p) sparse is drawn, not ignored: mean degree
  // p (n - 1) = 0.04 * 299 = 12 <= 2 * 8; at 0.06 (17.9) the degree bound wins.
  const auto sparse = LoadFleetConfig(testing::FleetYaml(), {"fleet.stations=300", "fleet.sessions_file=\"\"", "network.p=0.04"});
  EXPECT_EQ(sparse.graph.topology, Topology::kErdosRenyi);
  EXPECT_DOUBLE_EQ(sparse.graph.p, 0.04);
  const auto dense = LoadFleetConfig(testing::FleetYaml(), {"fleet.stations=300", "fleet.sessions_file=\"\"", "network.p=0.06"});
  EXPECT_EQ(dense.graph.topology, Topology::kRandomRegular);
  for (const int n : {101, 300}) {
    const Graph g = DrawnGraph({"fleet.stations=" + std::to_string(n), "fleet.sessions_file=\"\""});
    ASSERT_EQ(g.nodes, n);
    std::vector<int> degree(n, 0);
    std::vector<std::vector<int>> next(n);
    for (const Edge& e : g.edges) {
      ++degree[e.i], ++degree[e.j];
      next[e.i].push_back(e.j), next[e.j].push_back(e.i);
    }
    for (int i = 0; i < n; ++i) EXPECT_EQ(degree[i], 8) << "station " << i << " of " << n;
    std::vector<bool> seen(n, false);
    std::vector<int> todo{0};
    seen[0] = true;
    int reached = 1;
    while (!todo.empty()) {
      const int i = todo.back();
      todo.pop_back();
      for (const int j : next[i])
        if (!seen[j]) seen[j] = true, ++reached, todo.push_back(j);
    }
    EXPECT_EQ(reached, n);
  }
}

// Line (1-based) of the first line of `text` containing `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  std::stringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.find(needle) != std::string::npos) return n;
  }
  return -1;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

// An edited copy of fleet.yaml in a temp dir, its data paths made absolute (same lines).
// A second edit (from2 -> to2) when the error needs two places changed.
void ExpectError(const std::string& name, const std::string& from, const std::string& to,
                 const std::string& key, const std::string& line_needle, const std::string& from2 = "",
                 const std::string& to2 = "") {
  std::string text = Replace(testing::ReadText(testing::FleetYaml()), from, to);
  if (!from2.empty()) text = Replace(text, from2, to2);
  text = Replace(text, "  dir: data\n", "  dir: " + testing::DataDir().string() + "\n");
  text = Replace(text, "sessions_file: data/", "sessions_file: " + testing::DataDir().string() + "/");
  const auto path = testing::Scratch("fleet_" + name) / "fleet.yaml";
  testing::WriteText(path, text);
  try {
    LoadFleetConfig(path.string(), {});
    ADD_FAILURE() << "no error for " << name;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_EQ(e.line(), LineOf(text, line_needle)) << e.what();
  }
}

TEST(FleetConfig, BadKeysNameTheFileLineAndKey) {
  ExpectError("unknown", "  stations: 40\n", "  stations: 40\n  stationz: 4\n", "fleet.stationz", "stationz:");
  ExpectError("type", "  stations: 40\n", "  stations: forty\n", "fleet.stations", "stations: forty");
  ExpectError("tariff", "tariff: [nl_day_ahead, sce_tou_ev_4,", "tariff: [nl_day_ahead, tou_x,", "station.tariff",
              "tariff: [nl_day_ahead, tou_x");
  ExpectError("start", "start: \"2023-06-05T00:00\"", "start: \"2023-06-31\"", "fleet.start", "start:");
  ExpectError("mode", "  mode: capacity", "  mode: cap", "grid.mode", "mode: cap");
  ExpectError("net", "  hub_weight: 1.0", "  hub_weight: 1.0\n  hub: 2", "network.hub", "  hub: 2");
  // 40 stations: a random_regular degree must stay below 40.
  ExpectError("degree", "  topology: auto\n", "  topology: random_regular\n", "network.degree", "degree: 40",
              "  degree: 8\n", "  degree: 40\n");
  ExpectError("dyn", "  dynamics: adaptive-sign", "  dynamics: adaptive-sine", "dynamics.dynamics", "adaptive-sine");
  ExpectError("lcm", "  channel_prefix: PEV_", "  channel_prefix: PEV_\n  port: 1", "lcm.port", "port: 1");
  ExpectError("top", "lcm:\n", "extra: 1\nlcm:\n", "extra", "extra: 1");
  ExpectError("unserved", "  unserved_eur_per_kwh: 1.0", "  unserved_eur_per_kwh: -1", "station.unserved_eur_per_kwh",
              "unserved_eur_per_kwh: -1");
  ExpectError("arrivals", "  arrivals: plugged_in", "  arrivals: tomorrow", "fleet.arrivals", "arrivals: tomorrow");
  ExpectError("reserve", "  arrivals: plugged_in", "  arrivals: forecast\n  forecast_reserve_share: 1.5",
              "fleet.forecast_reserve_share", "forecast_reserve_share: 1.5");
  ExpectError("congestion", "  arrivals: plugged_in", "  arrivals: forecast\n  forecast_congestion_eur_per_kwh: -0.1",
              "fleet.forecast_congestion_eur_per_kwh", "forecast_congestion_eur_per_kwh: -0.1");
  ExpectError("priority", "  departure_priority: 8", "  departure_priority: -2", "station.departure_priority",
              "departure_priority: -2");
  ExpectError("window", "  departure_priority_slots: 8", "  departure_priority_slots: 2.5",
              "station.departure_priority_slots", "departure_priority_slots: 2.5");
  ExpectError("unit", "  departure_priority: 8", "  departure_priority: 8\n  charger_unit: [W, kW]", "station.charger_unit",
              "charger_unit: [W, kW]");
  ExpectError("phases", "  departure_priority: 8", "  departure_priority: 8\n  charger_phases: 4", "station.charger_phases",
              "charger_phases: 4");
  ExpectError("mweight", "  multiplier_every: 20", "  multiplier_every: 20\n  multiplier_weight: 0",
              "dynamics.multiplier_weight", "multiplier_weight: 0");
}

TEST(FleetConfig, DefaultsWithOnlyAFleetSection) {
  const auto dir = testing::Scratch("fleet_min");
  const auto path = dir / "fleet.yaml";
  testing::WriteText(path, "fleet:\n  stations: 3\n");
  const FleetConfig c = LoadFleetConfig(path.string(), {});
  EXPECT_EQ(c.stations, 3);
  EXPECT_EQ(c.horizon, 0);
  EXPECT_EQ(c.station_specs.size(), 3u);
  EXPECT_EQ(c.station_specs[2].tariff, "nl_day_ahead");
  EXPECT_EQ(c.data.dir, (dir / "data").string()) << "relative to the config file";
  EXPECT_TRUE(c.sessions_file.empty());
  EXPECT_EQ(c.lcm.url, "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(c.lcm.channel_prefix, "PEV_");
  EXPECT_EQ(c.dynamics_label, "accel-sign/edge");
  for (const StationSpec& s : c.station_specs) EXPECT_FALSE(s.charger) << "the exact actuator by default";
  // station.charger_*: cycled over the stations like the other station keys.
  const FleetConfig m = LoadFleetConfig(path.string(), {"station.charger_unit=[W, A, exact]", "station.charger_phases=[3, 1]",
                                                        "station.charger_min_current_a=6"});
  ASSERT_TRUE(m.station_specs[0].charger && m.station_specs[1].charger);
  EXPECT_EQ(*m.station_specs[0].charger, (ocpp::ChargerResolution{ocpp::RateUnit::kW, 3, 230.0, 6.0}));
  EXPECT_EQ(*m.station_specs[1].charger, (ocpp::ChargerResolution{ocpp::RateUnit::kA, 1, 230.0, 6.0}));
  EXPECT_FALSE(m.station_specs[2].charger);
}

}  // namespace
}  // namespace pevsched

namespace pevsched {
namespace {

// grid.signals: openadr3 and its openadr: section (docs/config.md, docs/openadr.md): each bad
// key named with its file and line, in fleet.yaml edited at the grid: and lcm: sections.
const std::string kGridLine = "  mode: capacity              # P is a cap; unused headroom s >= 0 is free\n";
const std::string kSignalled = "  mode: capacity\n  signals: openadr3\n";
const std::string kSection =
    "openadr:\n  url: http://127.0.0.1:31102\n  program: feeder\n  client_id: c\n  client_secret: s\n"
    "  signal_file: /tmp/sig.json\n  default_cap_kw: 150\n  safe_cap_kw: 60\n";

TEST(FleetConfig, OpenAdrKeysAreCheckedWithFileLineAndKey) {
  ExpectError("signals", kGridLine, "  mode: capacity\n  signals: vtn\n", "grid.signals", "signals: vtn");
  ExpectError("tariff_needs_signal", "tariff: [nl_day_ahead, sce_tou_ev_4,", "tariff: [grid_signal, sce_tou_ev_4,",
              "station.tariff", "tariff: [grid_signal");
  const std::string cap = "safe_cap_kw: 60";
  // name, from, to, the key named, the line it is on
  const std::vector<std::array<std::string, 5>> bad = {
      {"url", "url: http://127.0.0.1:31102", "url: ftp://x", "openadr.url", "url: ftp://x"},
      {"poll", cap, cap + "\n  poll_interval_s: -1", "openadr.poll_interval_s", "poll_interval_s:"},
      {"stale", cap, cap + "\n  stale_after_s: 5", "openadr.stale_after_s", "stale_after_s:"},
      {"cap", cap, "safe_cap_kw: -60", "openadr.safe_cap_kw", "safe_cap_kw:"},
      {"unknown", cap, cap + "\n  safe_kw: 1", "openadr.safe_kw", "safe_kw:"},
      {"fallback", cap, cap + "\n  fallback_tariff: tou_x", "openadr.fallback_tariff", "fallback_tariff:"},
      {"price", cap, cap + "\n  price_max_per_kwh: -20", "openadr.price_max_per_kwh", "price_max_per_kwh:"},
  };
  for (const auto& [name, from, to, key, needle] : bad)
    ExpectError("openadr_" + name, "lcm:", Replace(kSection, from, to) + "lcm:", key, needle, kGridLine, kSignalled);
}

TEST(FleetConfig, OpenAdrSectionNeedsTheSignalAndTheSignalItsSection) {
  for (const auto& [name, from, to] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"missing", kGridLine, kSignalled}, {"unasked", "lcm:", kSection + "lcm:"}}) {
    std::string text = Replace(testing::ReadText(testing::FleetYaml()), from, to);
    text = Replace(text, "  dir: data\n", "  dir: " + testing::DataDir().string() + "\n");
    text = Replace(text, "sessions_file: data/", "sessions_file: " + testing::DataDir().string() + "/");
    const auto path = testing::Scratch("fleet_openadr_" + name) / "fleet.yaml";
    testing::WriteText(path, text);
    try {
      LoadFleetConfig(path.string(), {});
      ADD_FAILURE() << "no error for " << name;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), path.string());
      EXPECT_EQ(e.key(), "openadr") << e.what();
    }
  }
  const FleetConfig c = LoadFleetConfig(testing::FleetYaml(), {"grid.signals=openadr3", "openadr.url=http://h:1/v",
                                                               "openadr.program=feeder", "openadr.client_id=c",
                                                               "openadr.client_secret=s", "openadr.signal_file=/tmp/x",
                                                               "openadr.default_cap_kw=150", "openadr.safe_cap_kw=60"});
  EXPECT_EQ(c.signals, SignalSource::kOpenAdr3);
  EXPECT_EQ(c.openadr.program, "feeder");
  EXPECT_EQ(c.openadr.policy.default_cap_kw, 150.0);
  EXPECT_EQ(c.openadr.policy.safe_cap_kw, 60.0);
}

}  // namespace
}  // namespace pevsched
