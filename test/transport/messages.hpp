#pragma once
// Fully populated example messages (every field away from its default) for the transport tests.
#include <cstdint>
#include <cmath>
#include <string>
#include <vector>

#include "protocol/codec.hpp"
#include "protocol/signal_record.hpp"

namespace pevsched::testing {

inline constexpr int64_t kFleet = 7;
inline constexpr int64_t kHorizon = 42;

inline pev::header_t Header(int32_t sender, int32_t iteration, int64_t seq) {
  pev::header_t h{};
  h.fleet_id = kFleet;
  h.horizon_id = kHorizon;
  h.sender_id = sender;
  h.iteration = iteration;
  h.seq = seq;
  return h;
}

inline std::vector<double> Ramp(int n, double base) {
  std::vector<double> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = base + 0.25 * i - 1e-3 * i * i;
  return v;
}

inline std::vector<std::vector<double>> Grid(int rows, int cols, double base) {
  std::vector<std::vector<double>> g;
  for (int r = 0; r < rows; ++r) g.push_back(Ramp(cols, base + 10.0 * r));
  return g;
}

inline pev::horizon_t MakeHorizon() {
  pev::horizon_t m{};
  m.header = Header(5, 0, 1);
  m.slots = 4;
  m.available_kw = Ramp(4, 120.5);
  m.seed = 987654321012345LL;
  m.stations = 3;
  m.config_hash = -1234567890123LL;
  m.start = 1;
  m.present = {1, 0, 1};
  SetSignalRecord({}, &m);  // grid.signals: file
  return m;
}

// The same horizon under grid.signals: openadr3: slots 1 and 2 capped at 25 kW by event "cut-7",
// slot 2 and 3 priced 0.31 per kWh by event "tariff-2", slots 0 and 3 at the default cap 60 kW.
inline pev::horizon_t MakeSignalledHorizon() {
  pev::horizon_t m = MakeHorizon();
  const double none = std::nan("");
  SetSignalRecord({false, {"default", "event", "event", "default"}, {"", "cut-7", "cut-7", ""},
                   {"", "", "tariff-2", "tariff-2"}, {60, 25, 25, 60}, {none, none, 0.31, 0.31}}, &m);
  return m;
}

inline pev::agent_problem_t MakeAgentProblem() {
  pev::agent_problem_t m{};
  m.header = Header(2, 0, 3);
  m.family = pev::agent_problem_t::FAMILY_GRID;
  m.slots = 3;
  m.a = 1.5;
  m.active = {1, 0, 1};
  m.x0 = Ramp(3, 2.0);
  m.price_per_kwh = Ramp(3, 0.31);
  m.slot_h = 0.25;
  m.gamma = 0.9;
  m.eta = 0.92;
  m.energy_weight = 4.5;
  m.num_targets = 2;
  m.target_from_slot = {0, 2};
  m.target_to_slot = {1, 3};
  m.target_energy_kwh = {33.3, 4.0};
  m.target_p_max_kw = {11.0, 7.4};
  m.target_value_per_kwh = {1.0, 1.5};
  m.penalty_kind = pev::agent_problem_t::PENALTY_SQUARED_HINGE;
  m.penalty_weight = 2.5;
  m.grid_mode = pev::agent_problem_t::GRID_CAPACITY;
  m.grid_quadratic = 0.01;
  m.grid_sigma = 3.0;
  return m;
}

inline pev::gradient_t MakeGradient(int32_t sender = 1, int32_t iteration = 9, int64_t seq = 17) {
  pev::gradient_t m{};
  m.header = Header(sender, iteration, seq);
  m.slots = 3;
  m.num_active = 3;
  m.num_spread = 3;
  m.z = Ramp(3, -0.5);
  m.x = Ramp(3, 7.0);
  m.f = 12.75;
  m.spread_hi = Ramp(3, 0.7);
  m.spread_lo = Ramp(3, -0.7);
  m.finished = pev::gradient_t::FINISH_PREVIOUS;
  m.criterion = "feasibility_drift";
  m.num_echoes = 2;
  m.echo_owner = {4, 6};
  m.echo_applied = Grid(2, 3, 0.125);
  return m;
}

inline pev::flux_t MakeFlux() {
  pev::flux_t m{};
  m.header = Header(3, 10, 18);
  m.slots = 2;
  m.num_active = 2;
  m.num_edges = 3;
  m.peer = {0, 4, 9};
  m.cumulative = Grid(3, 2, 1.5);
  m.last = Grid(3, 2, -0.03);
  return m;
}

inline pev::allocation_t MakeAllocation() {
  pev::allocation_t m{};
  m.header = Header(4, 300, 301);
  m.slots = 2;
  m.x = Ramp(2, 5.5);
  m.f = -3.25;
  m.iterations = 300;
  m.termination = "gradient_spread";
  m.num_edges = 2;
  m.peer = {1, 2};
  m.owner = {1, 0};
  m.applied = Grid(2, 2, 0.5);
  return m;
}

inline pev::plan_t MakePlan() {
  pev::plan_t m{};
  m.header = Header(5, 300, 2);
  m.slots = 2;
  m.stations = 3;
  m.x = Grid(3, 2, 3.0);
  m.s = Ramp(2, 0.01);
  m.balance_error_rel = 1e-13;
  m.committed = 1;
  m.reason = "committed";
  return m;
}

inline pev::benchmark_t MakeBenchmark() {
  pev::benchmark_t m{};
  m.header = Header(-2, 0, 0);
  m.slots = 2;
  m.agents = 3;
  m.f_star = 101.5;
  m.x_star = Grid(3, 2, 4.0);
  m.lambda_star = Ramp(2, 0.2);
  m.status = "Solve_Succeeded";
  m.solve_s = 0.042;
  return m;
}

// Senders 0..5 and the benchmark are known; iterations from 0 are current.
inline HeaderFilter Filter() {
  HeaderFilter f;
  f.fleet_id = kFleet;
  f.horizon_id = kHorizon;
  f.sender_min = 0;
  f.sender_max = 5;
  f.extra_senders = {-2};
  f.min_iteration = 0;
  return f;
}

}  // namespace pevsched::testing
