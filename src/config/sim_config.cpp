#include "config/sim_config.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "config/limits.hpp"
#include "config/seeds.hpp"

namespace pevsched {
namespace {

UniformRange ReadRange(const ConfigNode& node, const std::string& key, UniformRange fallback) {
  if (!node.Has(key)) return fallback;
  if (!node.IsMap(key)) {
    const double v = node.Double(key);
    return {v, v};
  }
  const ConfigNode r = node.Child(key);
  UniformRange out{r.Double("min"), r.Double("max")};
  r.RejectUnknownKeys();
  if (out.lo > out.hi) r.Fail("min", "expected min <= max");
  return out;
}

// The options' IsValid messages begin with the field they are about ("dt must be > 0"): the
// error names that key when this mapping has it, so a --set or --sweep of it is blamed, not
// the mapping's line in the file.
template <class T>
void Check(const T& options, const ConfigNode& node) {
  std::string error;
  if (options.IsValid(&error)) return;
  const std::string field = error.substr(0, error.find(' '));
  node.Fail(!field.empty() && node.Has(field) ? field : "", error);
}

QuadraticBoxInstanceOptions ReadInstance(const ConfigNode& node, uint64_t seed) {
  QuadraticBoxInstanceOptions o;
  const std::string family = node.String("family", "quadratic_box");
  if (family != "quadratic_box") node.Fail("family", "expected 'quadratic_box'");
  const int64_t agents = node.Int("agents", o.agents), slots = node.Int("slots", o.slots);
  node.RequireAtMost("agents", static_cast<double>(agents), limits::kMaxAgents, "agents");  // before the narrowing cast
  node.RequireAtMost("slots", static_cast<double>(slots), limits::kMaxHorizonSlots, "slots");
  o.agents = static_cast<int>(agents);
  o.slots = static_cast<int>(slots);
  if (node.Has("b")) o.b = node.Doubles("b");
  o.a = ReadRange(node, "a", o.a);
  o.g = ReadRange(node, "g", o.g);
  o.c = ReadRange(node, "c", o.c);
  o.x_min = node.Double("x_min", o.x_min);
  o.x_max = node.Double("x_max", o.x_max);
  const std::string penalty = node.String("penalty", "hinge");
  if (penalty == "hinge") o.penalty.kind = PenaltyKind::kHinge;
  else if (penalty == "squared_hinge") o.penalty.kind = PenaltyKind::kSquaredHinge;
  else node.Fail("penalty", "expected 'hinge' or 'squared_hinge'");
  o.penalty.weight = node.Double("penalty_weight", o.penalty.weight);
  o.seed = static_cast<uint64_t>(node.Int("seed", static_cast<int64_t>(DefaultSeed(seed, SeedStream::kInstance))));
  node.RejectUnknownKeys();
  Check(o, node);
  return o;
}

}  // namespace

void ReadNetwork(const ConfigNode& node, uint64_t seed, GraphOptions* g, EdgeScheduleOptions* s) {
  // `auto` is resolved here, the one place options become a graph, from the nodes already set.
  const std::string topology = node.String("topology", ToString(g->topology));
  g->p = node.Double("p", g->p);
  g->grid_rows = static_cast<int>(node.Int("grid_rows", g->grid_rows));
  const int64_t degree = node.Int("degree", g->degree);
  // Bounded both ways before the narrowing cast; generators.cpp says what a valid degree is.
  node.RequireAtMost("degree", static_cast<double>(degree), limits::kMaxAgents, "neighbours");
  g->degree = static_cast<int>(std::max<int64_t>(degree, -1));
  if (topology == kAutoTopologyName) g->topology = AutoTopology(g->nodes, g->p, g->degree);
  else if (!ParseTopology(topology, &g->topology))
    node.Fail("topology", "expected auto, erdos_renyi, ring, path, star, complete, grid_2d or random_regular");
  g->require_connected = node.Bool("require_connected", g->require_connected);
  if (!ParseWeightKind(node.String("weights", ToString(g->weights)), &g->weights))
    node.Fail("weights", "expected uniform, metropolis_hastings or random_range");
  g->weight = node.Double("weight", g->weight);
  g->weight_lo = node.Double("weight_min", g->weight_lo);
  g->weight_hi = node.Double("weight_max", g->weight_hi);
  g->seed = static_cast<uint64_t>(node.Int("seed", static_cast<int64_t>(DefaultSeed(seed, SeedStream::kGraph))));
  s->switching_groups = static_cast<int>(node.Int("switching_groups", s->switching_groups));
  s->dropout = node.Double("dropout", s->dropout);
  s->seed = ScheduleSeed(g->seed);
  node.RejectUnknownKeys();
  Check(*s, node);
  // The nodes are known by now (both readers set them first), so a bad degree is blamed on its key.
  std::string error;
  if (g->topology == Topology::kRandomRegular && !g->IsValid(&error) &&
      error.rfind("graph: degree", 0) == 0)
    node.Fail(node.Has("degree") ? "degree" : "topology", error);
}

NoiseOptions ReadNoise(const ConfigNode& node, uint64_t seed) {
  NoiseOptions o;
  if (!ParseNoiseKind(node.String("kind", "none"), &o.kind))
    node.Fail("kind", "expected none, gaussian, laplace, uniform or impulsive");
  if (node.Has("std") && node.Has("variance"))
    node.Fail("variance", "give either std or variance, not both");
  o.std = node.Has("variance") ? std::sqrt(node.Double("variance")) : node.Double("std", 0.0);
  if (node.Has("variance") && node.Double("variance") < 0.0)
    node.Fail("variance", "expected a variance >= 0");
  o.laplace_scale = node.Double("scale", 0.0);
  o.uniform_half_width = node.Double("half_width", 0.0);
  o.outlier_probability = node.Double("outlier_probability", 0.0);
  o.outlier_std = node.Double("outlier_std", 0.0);
  o.seed = static_cast<uint64_t>(node.Int("seed", static_cast<int64_t>(DefaultSeed(seed, SeedStream::kNoise))));
  node.RejectUnknownKeys();
  const double most = limits::kMaxNoiseScale;
  if (node.Has("variance")) node.RequireAtMost("variance", node.Double("variance"), most * most, "");
  else node.RequireAtMost("std", o.std, most, "");
  node.RequireAtMost("scale", o.laplace_scale, most, "");
  node.RequireAtMost("half_width", o.uniform_half_width, most, "");
  node.RequireAtMost("outlier_std", o.outlier_std, most, "");
  Check(o, node);
  const bool scaled = (o.kind == NoiseKind::kGaussian && o.std > 0) ||
                      (o.kind == NoiseKind::kLaplace && o.laplace_scale > 0) ||
                      (o.kind == NoiseKind::kUniform && o.uniform_half_width > 0) ||
                      (o.kind == NoiseKind::kImpulsive && (o.std > 0 || o.outlier_std > 0));
  if (o.kind != NoiseKind::kNone && !scaled)
    node.Fail("kind", fmt::format("noise '{}' needs its scale (std/variance, scale, half_width, "
                                  "or outlier_std)", ToString(o.kind)));
  return o;
}

TerminationOptions ReadTermination(const ConfigNode& node) {
  TerminationOptions o;
  o.max_iterations = node.Int("max_iterations", o.max_iterations);
  o.max_time = node.Double("max_time", o.max_time);
  o.spread_tolerance = node.Double("spread_tolerance", o.spread_tolerance);
  o.spread_window = static_cast<int>(node.Int("spread_window", o.spread_window));
  o.drift_tolerance = node.Double("drift_tolerance", o.drift_tolerance);
  node.RejectUnknownKeys();
  Check(o, node);
  return o;
}

DynamicsOptions ReadDynamics(const ConfigNode& node, const DynamicsOptions& defaults) {
  DynamicsOptions o = defaults;
  if (!ParseDynamicsKind(node.String("dynamics", ToString(o.kind)), &o.kind))
    node.Fail("dynamics", "expected sign, accel-sign, linear, accel-linear, finite-time, "
                          "saturated or adaptive-sign");
  if (!ParseAccounting(node.String("mode", ToString(o.mode)), &o.mode))
    node.Fail("mode", "expected node or edge");
  o.dt = node.Double("dt", o.dt);
  o.mu1 = node.Double("mu1", o.mu1);
  o.mu2 = node.Double("mu2", o.mu2);
  o.mu2_clip = node.Double("mu2_clip", o.mu2_clip);
  o.mu = node.Double("mu", o.mu);
  o.kappa = node.Double("kappa", o.kappa);
  o.alpha = node.Double("alpha", o.alpha);
  o.beta = node.Double("beta", o.beta);
  o.step_grow = node.Double("step_grow", o.step_grow);
  o.step_shrink = node.Double("step_shrink", o.step_shrink);
  o.step_min = node.Double("step_min", o.step_min);
  o.step_max = node.Double("step_max", o.step_max);
  o.multiplier_every = static_cast<int>(node.Int("multiplier_every", o.multiplier_every));
  o.multiplier_weight = node.Double("multiplier_weight", o.multiplier_weight);
  node.RequireAtMost("dt", o.dt, limits::kMaxStep, "");
  node.RequireAtMost("step_min", o.step_min, limits::kMaxStep, "");
  node.RequireAtMost("step_max", o.step_max, limits::kMaxStep, "");
  if (o.multiplier_every < 0) node.Fail("multiplier_every", "expected an integer >= 0 (0: no multipliers)");
  if (!(o.multiplier_weight > 0.0) || !std::isfinite(o.multiplier_weight))
    node.Fail("multiplier_weight", "expected a finite weight > 0 (per kWh^2)");
  Check(o, node);
  return o;
}

SimConfig ReadSimConfig(const ConfigNode& root) {
  SimConfig c;
  c.seed = static_cast<uint64_t>(root.Int("seed", 1));
  c.instance = ReadInstance(root.Child("problem"), c.seed);
  c.graph.nodes = c.instance.agents;
  if (root.Has("network")) ReadNetwork(root.Child("network"), c.seed, &c.graph, &c.schedule);
  else c.graph.seed = DefaultSeed(c.seed, SeedStream::kGraph);
  {
    std::string error;
    if (!c.graph.IsValid(&error)) root.Fail("network", error);
  }
  if (root.Has("noise")) c.noise = ReadNoise(root.Child("noise"), c.seed);
  if (root.Has("termination")) c.termination = ReadTermination(root.Child("termination"));
  for (const ConfigNode& item : root.Items("runs")) {
    RunSpec run;
    run.dynamics = ReadDynamics(item, DynamicsOptions{});
    run.label = item.String("label", fmt::format("{}/{}", ToString(run.dynamics.kind),
                                                 ToString(run.dynamics.mode)));
    item.RejectUnknownKeys();
    c.runs.push_back(run);
  }
  if (c.runs.empty()) root.Fail("runs", "expected at least one run");
  if (root.Has("output")) {
    const ConfigNode out = root.Child("output");
    c.output.record_every = static_cast<int>(out.Int("record_every", c.output.record_every));
    c.output.states_max_agents =
        static_cast<int>(out.Int("states_max_agents", c.output.states_max_agents));
    if (c.output.record_every < 1) out.Fail("record_every", "expected an integer >= 1");
    out.RejectUnknownKeys();
  }
  if (root.Has("ipopt")) {
    const ConfigNode ip = root.Child("ipopt");
    c.ipopt_tolerance = ip.Double("tolerance", c.ipopt_tolerance);
    if (!(c.ipopt_tolerance > 0)) ip.Fail("tolerance", "expected a number > 0");
    ip.RejectUnknownKeys();
  }
  root.RejectUnknownKeys();
  return c;
}

}  // namespace pevsched
