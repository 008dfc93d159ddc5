// The iteration kernel: accel-sign on Erdős–Rényi graphs of average degree 8, T = 96 slots,
// n = 40, 1e4 and 1e5 agents. Reports edge-slot updates per second (one ψ evaluation and one
// flux applied to both ends = one update) and the peak resident memory. The kernel's two
// ingredients are also timed alone: one noise draw, and one accel-sign ψ.
#include <sys/resource.h>

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "centralised/ipopt_solver.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "core/dynamics/psi.hpp"
#include "core/graph/generators.hpp"
#include "core/problem/paper_instance.hpp"

namespace {

using namespace pevsched;

struct Instance {
  Problem problem;
  Graph graph;
  EdgeSchedule schedule;
};

Instance Make(int n) {
  QuadraticBoxInstanceOptions o;
  o.agents = n;
  o.slots = 96;
  o.b.clear();
  for (int t = 0; t < 96; ++t) o.b.push_back(62.5 * n * (1.0 + 0.2 * std::sin(t / 15.0)));
  o.seed = 1;
  Instance in{MakeQuadraticBoxInstance(o), {}, {}};
  GraphOptions g;
  g.nodes = n;
  g.p = std::min(1.0, 8.0 / (n - 1));
  g.seed = 2;
  g.require_connected = n < 100000;  // see GraphOptions::require_connected
  std::string error;
  if (!MakeGraph(g, &in.graph, &error)) throw std::runtime_error(error);
  in.schedule = EdgeSchedule(in.graph, {});
  return in;
}

double PeakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

void RunKernel(benchmark::State& state, NoiseKind noise_kind, Accounting mode) {
  const Instance in = Make(static_cast<int>(state.range(0)));
  NoiseOptions no{noise_kind, 0.01};
  const NoiseModel noise(no);
  DynamicsOptions d;
  d.kind = DynamicsKind::kAccelSign;
  d.mode = mode;
  d.dt = 0.01;
  const int iterations = state.range(0) >= 100000 ? 2 : state.range(0) >= 10000 ? 10 : 500;
  TerminationOptions term;
  term.max_iterations = iterations;
  AllocationSolver solver(in.problem, in.graph, in.schedule, noise, d, term);
  solver.set_monitor_every(0);
  const AgentMatrix x0 = EqualShareStart(in.problem);
  for (auto _ : state) benchmark::DoNotOptimize(solver.Solve(x0).cost);
  const double updates = static_cast<double>(in.graph.edges.size()) * 96.0 * iterations;
  state.counters["edge_slot_updates_per_s"] =
      benchmark::Counter(updates, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["edges"] = static_cast<double>(in.graph.edges.size());
  state.counters["peak_rss_mib"] = PeakRssMiB();
}

void BM_AccelSignEdgeNoiseless(benchmark::State& s) { RunKernel(s, NoiseKind::kNone, Accounting::kEdge); }
void BM_AccelSignEdgeGaussian(benchmark::State& s) { RunKernel(s, NoiseKind::kGaussian, Accounting::kEdge); }
void BM_AccelSignNodeGaussian(benchmark::State& s) { RunKernel(s, NoiseKind::kGaussian, Accounting::kNode); }

// NoiseModel::Draw(receiver, sender, iteration, slot) as the fleet calls it, one slot at a time:
// 1e4 (receiver, sender, iteration) triples x 96 slots.
void BM_NoiseDraw(benchmark::State& state, NoiseKind kind) {
  NoiseOptions no{kind, 0.01};
  no.laplace_scale = 0.01;
  no.uniform_half_width = 0.01;
  no.outlier_probability = 0.05;
  no.outlier_std = 1.0;
  const NoiseModel noise(no);
  constexpr int kEdges = 10000, kSlots = 96;
  for (auto _ : state) {
    double sum = 0.0;
    for (uint32_t e = 0; e < kEdges; ++e)
      for (uint32_t t = 0; t < kSlots; ++t) sum += noise.Draw(e, e + 1, 7, t);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["draws_per_s"] = benchmark::Counter(double(kEdges) * kSlots, benchmark::Counter::kIsIterationInvariantRate);
}

// ψ of accel-sign (μ1 = 0.4, μ2 = 2, clip 1) on 1e6 arguments spread over 1e-4 .. 10.
void BM_AccelSignPsi(benchmark::State& state) {
  const AccelSignPsi psi{0.4, 2.0, 1.0};
  std::vector<double> u(1 << 20);
  for (size_t i = 0; i < u.size(); ++i)
    u[i] = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, -4.0 + 5.0 * ((i * 2654435761u) % 1000003) / 1000003.0);
  for (auto _ : state) {
    double sum = 0.0;
    for (double v : u) sum += psi(v);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["evals_per_s"] = benchmark::Counter(double(u.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_IpoptSameInstance(benchmark::State& state) {
  const Instance in = Make(static_cast<int>(state.range(0)));
  double solve_s = 0.0;
  for (auto _ : state) {
    const CentralisedSolution s = SolveCentralised(in.problem, IpoptOptions{});
    if (!s.ok()) state.SkipWithError(s.BriefReport().c_str());
    solve_s = s.solve_s;
  }
  state.counters["ipopt_solve_s"] = solve_s;
  state.counters["peak_rss_mib"] = PeakRssMiB();
}

BENCHMARK(BM_AccelSignEdgeNoiseless)->Arg(40)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_AccelSignEdgeGaussian)->Arg(40)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_AccelSignNodeGaussian)->Arg(40)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_NoiseDraw, gaussian, NoiseKind::kGaussian)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NoiseDraw, laplace, NoiseKind::kLaplace)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NoiseDraw, uniform, NoiseKind::kUniform)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NoiseDraw, impulsive, NoiseKind::kImpulsive)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AccelSignPsi)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IpoptSameInstance)->Arg(40)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
