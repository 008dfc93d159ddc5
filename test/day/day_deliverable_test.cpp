// The max-deliverable and leave-first LPs (day/day_deliverable.hpp), each checked against an
// independent computation: closed forms where the feeder cap cannot bind or only one session
// competes at a time, a max-flow (Edmonds-Karp) and its greedy prefix flows on small random
// instances, a hand-made congested instance whose answer is plain, the window rule by hand,
// and on the shipped default scenario the bound every cap-respecting schedule must obey.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <random>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "day/baselines.hpp"
#include "day/day_deliverable.hpp"
#include "day/day_kpis.hpp"
#include "day/day_report.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/pev_test_util.hpp"

namespace pevsched {
namespace {

IpoptOptions Tight() {
  IpoptOptions o;
  o.tolerance = 1e-9;
  return o;
}

double Sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// Every constraint of the LP holds at its solution.
void ExpectFeasible(const WindowLp& lp, const WindowLpSolution& s, double tol = 1e-6) {
  for (int t = 0; t < lp.slots(); ++t) EXPECT_LE(s.x_kw.col(t).sum(), lp.cap_kw[t] + tol) << "slot " << t;
  for (size_t j = 0; j < lp.sessions.size(); ++j) {
    const WindowSession& w = lp.sessions[j];
    EXPECT_LE(s.delivered_kwh[j], w.energy_kwh + tol) << "session " << j;
    for (int t = 0; t < lp.slots(); ++t) {
      EXPECT_GE(s.x_kw(j, t), 0.0);
      EXPECT_LE(s.x_kw(j, t), w.p_max_kw + tol);
      if (t < w.from_slot || t >= w.to_slot) {
        EXPECT_EQ(s.x_kw(j, t), 0.0) << "outside the window";
      }
    }
  }
}

// ---- an independent max-flow: source -> slot (cap * h) -> session (p_max * h) -> sink (E / eta),
// in kWh drawn. Edmonds-Karp terminates after O(V E) augmentations whatever the capacities.
class MaxFlow {
 public:
  explicit MaxFlow(int nodes) : cap_(nodes, std::vector<double>(nodes, 0.0)) {}
  void Add(int from, int to, double c) { cap_[from][to] += c; }
  double Run(int s, int t) {
    std::vector<std::vector<double>> r = cap_;
    const int n = static_cast<int>(r.size());
    double total = 0.0;
    for (;;) {
      std::vector<int> prev(n, -1);
      prev[s] = s;
      std::deque<int> q{s};
      while (!q.empty() && prev[t] < 0) {
        const int u = q.front();
        q.pop_front();
        for (int v = 0; v < n; ++v)
          if (prev[v] < 0 && r[u][v] > 1e-12) {
            prev[v] = u;
            q.push_back(v);
          }
      }
      if (prev[t] < 0) return total;
      double push = std::numeric_limits<double>::infinity();
      for (int v = t; v != s; v = prev[v]) push = std::min(push, r[prev[v]][v]);
      for (int v = t; v != s; v = prev[v]) {
        r[prev[v]][v] -= push;
        r[v][prev[v]] += push;
      }
      total += push;
    }
  }

 private:
  std::vector<std::vector<double>> cap_;
};

// Max kWh drawn by the sessions in `which` (all when empty).
double MaxDrawnKwh(const WindowLp& lp, const std::vector<int>& which) {
  const int T = lp.slots(), m = static_cast<int>(lp.sessions.size());
  const int src = 0, sink = 1 + T + m;
  MaxFlow f(sink + 1);
  for (int t = 0; t < T; ++t) f.Add(src, 1 + t, lp.cap_kw[t] * lp.slot_h);
  for (int j : which) {
    const WindowSession& w = lp.sessions[j];
    for (int t = w.from_slot; t < w.to_slot; ++t) f.Add(1 + t, 1 + T + j, w.p_max_kw * lp.slot_h);
    f.Add(1 + T + j, sink, w.energy_kwh / w.eta);
  }
  return f.Run(src, sink);
}

WindowLp RandomInstance(std::mt19937* rng, int sessions, int slots) {
  std::uniform_real_distribution<double> cap(0.0, 20.0), pmax(3.0, 11.0), energy(0.5, 12.0);
  std::uniform_int_distribution<int> slot(0, slots - 1);
  WindowLp lp;
  lp.cap_kw.resize(slots);
  for (int t = 0; t < slots; ++t) lp.cap_kw[t] = cap(*rng);
  for (int j = 0; j < sessions; ++j) {
    WindowSession w;
    int a = slot(*rng), b = slot(*rng);
    if (a > b) std::swap(a, b);
    w.from_slot = a;
    w.to_slot = b + 1;
    w.departure_slot = w.to_slot;
    w.departed = true;
    w.p_max_kw = pmax(*rng);
    w.eta = 0.95;
    w.energy_kwh = energy(*rng);
    lp.sessions.push_back(w);
  }
  return lp;
}

std::vector<double> StoredWeights(const WindowLp& lp) {
  std::vector<double> w;
  for (const WindowSession& s : lp.sessions) w.push_back(s.eta);
  return w;
}

TEST(DeliverableLp, EqualsTheMaxFlowOnRandomInstances) {
  std::mt19937 rng(20240611);
  int congested = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const WindowLp lp = RandomInstance(&rng, 6, 10);
    std::vector<int> all(lp.sessions.size());
    std::iota(all.begin(), all.end(), 0);
    const WindowLpSolution s = SolveWindowLp(lp, StoredWeights(lp), Tight());
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_NEAR(Sum(s.delivered_kwh), 0.95 * MaxDrawnKwh(lp, all), 1e-6) << "trial " << trial;
    ExpectFeasible(lp, s);
    double uncapped = 0.0;
    for (const WindowSession& w : lp.sessions)
      uncapped += std::min(w.energy_kwh, w.eta * 0.25 * w.p_max_kw * (w.to_slot - w.from_slot));
    congested += Sum(s.delivered_kwh) < uncapped - 0.1 ? 1 : 0;
  }
  EXPECT_GE(congested, 4) << "too few instances where the feeder binds";
}

// Leave first = the polymatroid greedy: in leave-first order, session k gets
// maxflow(first k) - maxflow(first k-1). The weighted LP must reach that vector exactly.
TEST(ServableLp, IsTheGreedyLeaveFirstVectorOfPrefixMaxFlows) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    const WindowLp lp = RandomInstance(&rng, 6, 10);
    std::vector<int> order(lp.sessions.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const WindowSession &x = lp.sessions[a], &y = lp.sessions[b];
      if (x.departure_slot != y.departure_slot) return x.departure_slot < y.departure_slot;
      if (x.energy_kwh != y.energy_kwh) return x.energy_kwh < y.energy_kwh;
      return a < b;
    });
    const WindowLpSolution s = SolveWindowLp(lp, LeaveFirstWeights(lp), Tight());
    ASSERT_TRUE(s.ok()) << s.message;
    std::vector<int> prefix;
    double before = 0.0;
    for (int j : order) {
      prefix.push_back(j);
      const double now = MaxDrawnKwh(lp, prefix);
      EXPECT_NEAR(s.delivered_kwh[j], 0.95 * (now - before), 1e-5) << "trial " << trial << " session " << j;
      before = now;
    }
    ExpectFeasible(lp, s);
  }
}

TEST(ServableLp, LeaveFirstWeightsFallWithDepartureAndBreakTiesBySmallerNeed) {
  WindowLp lp;
  lp.cap_kw = Eigen::VectorXd::Constant(4, 1.0);
  for (auto [dep, e] : {std::pair<int64_t, double>{4, 5.0}, {2, 1.0}, {4, 2.0}, {3, 9.0}}) {
    WindowSession w;
    w.departure_slot = dep;
    w.energy_kwh = e;
    lp.sessions.push_back(w);
  }
  const std::vector<double> omega = LeaveFirstWeights(lp);
  // Order: (2, 1.0), (3, 9.0), (4, 2.0), (4, 5.0).
  EXPECT_GT(omega[1], omega[3]);
  EXPECT_GT(omega[3], omega[2]);
  EXPECT_GT(omega[2], omega[0]);
  for (double w : omega) {
    EXPECT_GT(w, 1.0);
    EXPECT_LE(w, 2.0);
  }
}

// Three EVs on a 10 kW feeder for 4 slots of 15 min (10 kWh in all, eta = 1). A leaves at slot 2
// and needs 5 kWh: all of slots 0 and 1. B and C stay to slot 4 and need 5 and 2 kWh; after A
// only 5 kWh remain. Plainly, at most two can be filled, and serving A first then the smaller
// C leaves B 3 kWh: 2 of 3 servable, all 10 kWh deliverable.
WindowLp ThreeEvs() {
  WindowLp lp;
  lp.cap_kw = Eigen::VectorXd::Constant(4, 10.0);
  auto ev = [](int from, int to, double e) {
    WindowSession w;
    w.from_slot = from;
    w.to_slot = to;
    w.departure_slot = to;
    w.departed = true;
    w.p_max_kw = 11.0;
    w.eta = 1.0;
    w.energy_kwh = e;
    return w;
  };
  lp.sessions = {ev(0, 4, 5.0), ev(0, 2, 5.0), ev(0, 4, 2.0)};  // B, A, C
  return lp;
}

TEST(ServableLp, ThreeEvsOnACongestedFeederTwoOfThreeServable) {
  const DayDeliverable d = ComputeDayDeliverable(ThreeEvs(), Tight());
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d.max_deliverable_kwh, 10.0, 1e-6);
  EXPECT_NEAR(d.servable_lp.delivered_kwh[1], 5.0, 1e-6);  // A, leaves first
  EXPECT_NEAR(d.servable_lp.delivered_kwh[2], 2.0, 1e-6);  // C, the smaller need of the tie
  EXPECT_NEAR(d.servable_lp.delivered_kwh[0], 3.0, 1e-6);  // B, what is left
  EXPECT_EQ(d.sessions_departed, 3);
  EXPECT_EQ(d.sessions_fully_servable, 2);
  EXPECT_NEAR(d.sessions_fully_servable_share, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(d.max_deliverable_departed_kwh, 10.0, 1e-6);
  ExpectFeasible(ThreeEvs(), d.servable_lp);
}

TEST(ServableLp, SessionsStillPluggedInCompeteButAreNotCounted) {
  WindowLp lp = ThreeEvs();
  lp.sessions[0].departed = false;  // B stays past the window: ranked last (departure 4 > 2)
  lp.sessions[0].departure_slot = 9;
  const DayDeliverable d = ComputeDayDeliverable(lp, Tight());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.sessions_departed, 2);
  EXPECT_EQ(d.sessions_fully_servable, 2);
  EXPECT_NEAR(d.max_deliverable_departed_kwh, 7.0, 1e-6);
  EXPECT_NEAR(d.max_deliverable_kwh, 10.0, 1e-6);
}

TEST(DeliverableLp, NothingToDeliverIsZeroAndSolved) {
  WindowLp lp = ThreeEvs();
  lp.cap_kw.setZero();
  const DayDeliverable d = ComputeDayDeliverable(lp, Tight());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.max_deliverable_kwh, 0.0);
  EXPECT_EQ(d.sessions_fully_servable, 0);
}

// ---- on real data

FleetInputs Fleet(std::vector<std::string> sets) { return LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), sets)); }

// The closed form where no two sessions compete: each gets min(E', eta h sum_t min(p_max, P+)).
double IsolatedClosedForm(const FleetInputs& in, const DayProblem& day) {
  const int64_t k0 = day.first_slot, k1 = k0 + day.problem.slots - 1;
  double total = 0.0;
  for (int j : day.session_of_agent) {
    const Session& s = in.sessions[j];
    const double eta = 0.95, pmax = std::min(11.0, s.max_power_kw);
    double room = 0.0;
    for (int64_t k = std::max(s.arrival_slot, k0); k < std::min(s.departure_slot, k1 + 1); ++k)
      room += eta * 0.25 * std::min(pmax, std::max(day.problem.b[k - k0], 0.0));
    double need = s.energy_kwh;
    if (s.departure_slot > k1 + 1) need = std::max(s.energy_kwh - eta * 0.25 * pmax * (s.departure_slot - k1 - 1), 0.0);
    total += std::min(need, room);
  }
  return total;
}

TEST(DeliverableLp, UncongestedDefaultWindowIsEachSessionsOwnLimit) {
  const FleetInputs in = Fleet({"grid.transformer_kw=100000"});
  const DayProblem day = BuildDayProblem(in, 64, 71);
  ASSERT_GT(day.session_of_agent.size(), 10u);
  const WindowLp lp = BuildWindowLp(in, day);
  const DayDeliverable d = ComputeDayDeliverable(lp, Tight());
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d.max_deliverable_kwh, IsolatedClosedForm(in, day), 1e-6);
  // Nothing competes: every departed session is servable iff it alone can be filled.
  int alone = 0, departed = 0;
  for (const WindowSession& w : lp.sessions) {
    if (!w.departed) continue;
    ++departed;
    alone += w.energy_kwh - w.eta * 0.25 * w.p_max_kw * (w.to_slot - w.from_slot) <= 0.01 * w.energy_kwh ? 1 : 0;
  }
  EXPECT_EQ(d.sessions_departed, departed);
  EXPECT_EQ(d.sessions_fully_servable, alone);
}

TEST(DeliverableLp, OneStationUnderABindingFeederIsTheClosedForm) {
  // One household and a 5 kW transformer: P(t) is below the charger in every slot. A fleet needs
  // two stations (its graph); the second one's sessions are dropped, so one EV at a time competes.
  FleetInputs in = Fleet({"fleet.stations=2", "fleet.sessions_file=\"\"", "grid.transformer_kw=5",
                          "grid.households=1"});
  std::erase_if(in.sessions, [](const Session& s) { return s.station != 0; });
  const DayProblem day = BuildDayProblem(in, 0, 191);
  ASSERT_GE(day.session_of_agent.size(), 1u);
  const DayDeliverable d = ComputeDayDeliverable(BuildWindowLp(in, day), Tight());
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d.max_deliverable_kwh, IsolatedClosedForm(in, day), 1e-6);
  // ... and the feeder, not the chargers, is what limits it.
  double uncapped = 0.0;
  for (const WindowSession& w : BuildWindowLp(in, day).sessions)
    uncapped += std::min(w.energy_kwh, w.eta * 0.25 * w.p_max_kw * (w.to_slot - w.from_slot));
  EXPECT_LT(d.max_deliverable_kwh, uncapped - 1.0);
}

TEST(DayWindowRule, SessionsArrivedBeforeTheWindowCountWhatWasDeliverableFromK0On) {
  Session s;
  s.arrival_slot = 60;
  s.departure_slot = 66;
  s.energy_kwh = 20.0;
  s.max_power_kw = 7.4;
  StationSpec spec;
  spec.p_max_kw = 11.0;
  spec.eta = 0.95;
  EXPECT_NEAR(RequestedInWindowKwh(s, spec, 64), 0.95 * 0.25 * 7.4 * 2, 1e-12);
  EXPECT_EQ(RequestedInWindowKwh(s, spec, 60), 20.0);  // arrived in the window: the request as is
  s.energy_kwh = 1.0;
  EXPECT_EQ(RequestedInWindowKwh(s, spec, 64), 1.0);   // little enough to be deliverable after k0

  // On the default scenario, by hand from the raw sessions.
  const FleetInputs in = Fleet({});
  const int64_t k0 = 64, k1 = 71;
  const DayProblem day = BuildDayProblem(in, k0, k1);
  double requested = 0.0;
  int before = 0, capped = 0;
  for (const Session& e : in.sessions) {
    if (e.departure_slot <= k0 || e.arrival_slot > k1) continue;
    before += e.arrival_slot < k0 ? 1 : 0;
    if (e.departure_slot > k1 + 1) continue;
    double r = e.energy_kwh;
    if (e.arrival_slot < k0) {
      const double most = 0.95 * 0.25 * std::min(11.0, e.max_power_kw) * static_cast<double>(e.departure_slot - k0);
      capped += most < r ? 1 : 0;
      r = std::min(r, most);
    }
    requested += r;
  }
  ASSERT_GT(capped, 0) << "no departed session of the window was capped by the rule";
  const DaySchedule nothing(k0, static_cast<int>(k1 - k0 + 1), in.config.stations);
  const DayKpis k = ComputeDayKpis(in, day, nothing);
  EXPECT_NEAR(k.energy_requested_kwh, requested, 1e-9);
  EXPECT_NEAR(k.unmet_energy_kwh, requested, 1e-9);
  const DayDeliverable d = ComputeDayDeliverable(BuildWindowLp(in, day), Tight());
  EXPECT_EQ(d.sessions_arrived_before_window, before);
}

// What a schedule delivers against the LP, and the LP bound relaxed by what the schedule drew
// over the cap: each kW over P(t) in a slot stores at most eta * 0.25 kWh more, so
// delivered <= max_deliverable + 0.95 * 0.25 * grid_error for any schedule through the charger.
struct AgainstMax {
  double share = 0.0, share_bound = 0.0, over_kw_slots = 0.0;
};

AgainstMax Against(const FleetInputs& in, const DayProblem& day, const DaySchedule& schedule, double f_star,
                   double max_kwh) {
  const DayKpis k = ComputeDayKpis(in, day, schedule);
  const nlohmann::json j = KpisJson(in.config, k, f_star, max_kwh);
  return {j["delivered_vs_max_share"].get<double>(), 1.0 + 0.95 * 0.25 * k.grid_error_kw_slots / max_kwh,
          k.grid_error_kw_slots};
}

// The default scenario on a short evening window: the offline optimum and the centralised MPC
// deliver no more than the hard-cap LP allows.
TEST(DeliverableLp, OfflineAndCentralisedMpcStayWithinTheMaxOnTheDefaultScenario) {
  const FleetInputs in = Fleet({});
  const int64_t k0 = 64, k1 = 71;
  const DayProblem day = BuildDayProblem(in, k0, k1);
  const WindowLp lp = BuildWindowLp(in, day);
  const DayDeliverable d = ComputeDayDeliverable(lp, Tight());
  ASSERT_TRUE(d.ok());
  ExpectFeasible(lp, d.max_lp);
  ExpectFeasible(lp, d.servable_lp);
  EXPECT_GT(d.max_deliverable_kwh, 0.0);
  EXPECT_LE(d.max_deliverable_departed_kwh, d.max_deliverable_kwh + 1e-6);
  const OfflineRun offline = RunOffline(in, day, Tight());
  ASSERT_TRUE(offline.solution.ok()) << offline.solution.BriefReport();
  const CentralisedMpcRun mpc = RunCentralisedMpc(in, k0, k1, Tight());
  EXPECT_EQ(mpc.horizons_failed, 0);
  for (const auto& [name, schedule] : {std::pair<const char*, const DaySchedule*>{"offline", &offline.schedule},
                                       {"centralised_mpc", &mpc.schedule}}) {
    const AgainstMax a = Against(in, day, *schedule, offline.solution.f_star, d.max_deliverable_kwh);
    EXPECT_LE(a.share, 1.0 + 1e-6) << name << ": over the cap " << a.over_kw_slots << " kW*slot";
    EXPECT_GT(a.share, 0.9) << name;
  }
}

// The whole default day is congested in the evening. The offline optimum and the MPC only
// penalise going over P (capacity mode, sigma_g), so they may beat the hard-cap LP, but only by
// what they drew over the cap.
TEST(DeliverableLp, OnTheWholeDefaultDaySchedulesBeatTheHardCapOnlyByWhatTheyDrewOverIt) {
  const FleetInputs in = Fleet({});
  const int64_t k0 = 0, k1 = 95;
  const DayProblem day = BuildDayProblem(in, k0, k1);
  const WindowLp lp = BuildWindowLp(in, day);
  const DayDeliverable d = ComputeDayDeliverable(lp, Tight());
  ASSERT_TRUE(d.ok());
  ExpectFeasible(lp, d.max_lp);
  ExpectFeasible(lp, d.servable_lp);
  double uncapped = 0.0;
  for (const WindowSession& w : lp.sessions)
    uncapped += std::min(w.energy_kwh, w.eta * 0.25 * w.p_max_kw * (w.to_slot - w.from_slot));
  ASSERT_LT(d.max_deliverable_kwh, uncapped - 1.0) << "the feeder does not bind on the default day";
  EXPECT_LT(d.sessions_fully_servable_share, 1.0);
  const OfflineRun offline = RunOffline(in, day, Tight());
  ASSERT_TRUE(offline.solution.ok()) << offline.solution.BriefReport();
  const CentralisedMpcRun mpc = RunCentralisedMpc(in, k0, k1, Tight());
  const DaySchedule uncontrolled = RunUncontrolled(in, k0, k1);
  for (const auto& [name, schedule] : {std::pair<const char*, const DaySchedule*>{"offline", &offline.schedule},
                                       {"centralised_mpc", &mpc.schedule}, {"uncontrolled", &uncontrolled}}) {
    const AgainstMax a = Against(in, day, *schedule, offline.solution.f_star, d.max_deliverable_kwh);
    EXPECT_LE(a.share, a.share_bound + 1e-6) << name << ": over the cap " << a.over_kw_slots << " kW*slot";
  }
}

}  // namespace
}  // namespace pevsched
