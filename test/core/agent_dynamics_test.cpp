// AgentDynamics, the fleet agent's local dynamics without a bus, against AllocationSolver: one
// AgentDynamics per agent, fed its neighbours' z rows and (edge accounting) their owners' flux
// rows exactly as a loss-free fleet would deliver them, must give the simulator's x at every
// iteration bit for bit, for every dynamics, both accountings, with noise, masks, switching
// edges and energy targets with their multipliers.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "core/dynamics/agent_dynamics.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "core/graph/generators.hpp"
#include "core/problem/agent_cost.hpp"
#include "core/problem/paper_instance.hpp"

namespace pevsched {
namespace {

constexpr int kAgents = 9, kSlots = 7, kIterations = 40;

// Three agents are stations with an energy target, and absent in two slots each.
AllocationInstance MakeInstance(DynamicsKind kind, Accounting mode, NoiseKind noise) {
  QuadraticBoxInstanceOptions o;
  o.agents = kAgents;
  o.slots = kSlots;
  o.b.clear();
  for (int t = 0; t < kSlots; ++t) o.b.push_back(40.0 * kAgents + 5.0 * t);
  o.a = {0.5, 2.0};
  o.g = {0.01, 0.05};
  o.seed = 5;
  AllocationInstance in;
  in.problem = MakeQuadraticBoxInstance(o);
  in.problem.active.assign(static_cast<size_t>(kAgents) * kSlots, 1);
  for (int i = 0; i < 3; ++i) {
    PevStationCost c;
    c.price_per_kwh = Eigen::VectorXd::Constant(kSlots, 0.2 + 0.05 * i);
    c.slot_h = 0.25;
    c.gamma = 0.01;
    c.eta = 0.9;
    c.energy_weight = 1.0;
    c.penalty = Penalty{PenaltyKind::kSquaredHinge, 1.0};
    c.targets = {EnergyTarget{0, kSlots, 30.0 + 10.0 * i, 11.0, 1.0}};
    in.problem.costs[i] = c;
    in.problem.active[i * kSlots + 2 + i] = 0;
    in.problem.active[i * kSlots + 5] = 0;
  }
  GraphOptions g;
  g.nodes = kAgents;
  g.p = 0.5;
  g.seed = 6;
  std::string error;
  EXPECT_TRUE(MakeGraph(g, &in.graph, &error)) << error;
  EdgeScheduleOptions s;
  s.switching_groups = 2;
  in.schedule = EdgeSchedule(in.graph, s);
  in.noise = NoiseOptions{noise, 0.05};
  in.noise.seed = 11;
  in.dynamics.kind = kind;
  in.dynamics.mode = mode;
  in.dynamics.dt = kind == DynamicsKind::kLinear ? 0.2 : 0.02;
  in.dynamics.multiplier_every = 5;
  in.termination.max_iterations = kIterations;
  in.x0 = EqualShareStart(in.problem);
  return in;
}

// The fleet's iterations without a bus: x of every agent at the start of each iteration.
std::vector<AgentMatrix> RunAgents(const AllocationInstance& in) {
  std::vector<std::unique_ptr<AgentDynamics>> agents;
  for (int i = 0; i < kAgents; ++i) agents.push_back(std::make_unique<AgentDynamics>(in, i));
  std::vector<AgentMatrix> xs;
  for (int64_t k = 0; k <= kIterations; ++k) {
    AgentMatrix x(kAgents, kSlots);
    for (int i = 0; i < kAgents; ++i) {
      agents[i]->ComputeGradient(k);
      for (int t = 0; t < kSlots; ++t) x(i, t) = agents[i]->x()[t];
    }
    xs.push_back(x);
    if (k == kIterations) break;
    for (auto& a : agents) a->BeginStep();
    for (auto& a : agents)
      for (size_t n = 0; n < a->edges().size(); ++n)
        a->ComputeFlux(n, k, agents[a->edges()[n].peer]->z().data());
    for (auto& a : agents) {
      if (!a->edge_mode()) break;
      for (size_t n = 0; n < a->edges().size(); ++n) {
        const IncidentEdge& e = a->edges()[n];
        if (e.owner) continue;
        // The owner's flux message for this edge: its row (zeros when it computed none).
        const AgentDynamics& owner = *agents[e.peer];
        size_t m = 0;
        while (owner.edges()[m].edge != e.edge) ++m;
        const std::vector<double> last = owner.delta(m).empty() ? std::vector<double>(kSlots, 0.0) : owner.delta(m);
        EXPECT_TRUE(a->InStep(n, k));
        a->ApplyOwnerFlux(n, k, true, last, owner.counters()[m]);
      }
    }
    for (auto& a : agents) a->FinishStep();
  }
  return xs;
}

TEST(AgentDynamics, EveryAgentAloneReproducesTheSimulatorBitForBit) {
  for (DynamicsKind kind : {DynamicsKind::kSign, DynamicsKind::kAccelSign, DynamicsKind::kLinear,
                            DynamicsKind::kAccelLinear, DynamicsKind::kFiniteTime,
                            DynamicsKind::kSaturated, DynamicsKind::kAdaptiveSign})
    for (Accounting mode : {Accounting::kEdge, Accounting::kNode})
      for (NoiseKind noise : {NoiseKind::kNone, NoiseKind::kGaussian}) {
        const AllocationInstance in = MakeInstance(kind, mode, noise);
        const std::string what = std::string(ToString(kind)) + "/" + ToString(mode) + "/" + ToString(noise);
        AllocationSolver solver(in);
        std::string error;
        ASSERT_TRUE(solver.IsValid(&error)) << what << ": " << error;
        std::vector<AgentMatrix> expected;
        solver.Solve(in.x0, [&](const IterationView& v) { expected.push_back(v.x); });
        const std::vector<AgentMatrix> got = RunAgents(in);
        ASSERT_EQ(got.size(), expected.size()) << what;
        for (size_t k = 0; k < got.size(); ++k)
          for (int i = 0; i < kAgents; ++i)
            for (int t = 0; t < kSlots; ++t)
              ASSERT_EQ(got[k](i, t), expected[k](i, t)) << what << " k = " << k << " agent " << i << " slot " << t;
        // Not a trivial agreement: the dynamics moved x.
        EXPECT_GT((expected.back() - expected.front()).cwiseAbs().maxCoeff(), 1e-3) << what;
      }
}

}  // namespace
}  // namespace pevsched
