#include "sim/sim_outputs.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "sim/problem_json.hpp"

namespace pevsched {
namespace {

std::string LevelKey(double level) { return fmt::format("{:.0e}", level); }

// Labels carry sweep parameters such as "[dt=0.1,mu2_clip=5]": quote them (RFC 4180).
std::string CsvField(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

nlohmann::json ParamsJson(const DynamicsOptions& d) {
  nlohmann::json p = {{"dt", d.dt}};
  switch (d.kind) {
    case DynamicsKind::kAccelSign:
      p["mu1"] = d.mu1, p["mu2"] = d.mu2, p["mu2_clip"] = d.mu2_clip;
      break;
    case DynamicsKind::kFiniteTime: p["mu"] = d.mu; break;
    case DynamicsKind::kSaturated: p["kappa"] = d.kappa; break;
    case DynamicsKind::kAdaptiveSign:
      p["step_grow"] = d.step_grow, p["step_shrink"] = d.step_shrink;
      p["step_min"] = d.step_min, p["step_max"] = d.step_max;
      break;
    default: break;
  }
  return p;
}

nlohmann::json RunJson(const RunResult& r) {
  const AllocationSummary& s = r.summary;
  nlohmann::json ttr = nlohmann::json::object(), itr = nlohmann::json::object();
  for (const auto& [level, t] : r.time_to_residual) ttr[LevelKey(level)] = t;
  for (const auto& [level, k] : r.iterations_to_residual) itr[LevelKey(level)] = k;
  nlohmann::json params = ParamsJson(r.spec.dynamics);
  if (r.spec.dynamics.kind == DynamicsKind::kAccelLinear) params["alpha"] = s.alpha, params["beta"] = s.beta;
  return {{"label", r.spec.label},
          {"dynamics", ToString(s.dynamics)},
          {"mode", ToString(s.mode)},
          {"params", params},
          {"iterations", s.iterations},
          {"result_iteration", s.result_iteration},
          {"f_final", s.cost},
          {"final_relative_residual", r.final_relative_residual},
          {"max_feasibility_error", s.max_balance_error},
          {"final_spread", s.final_spread},
          {"x_gap_inf", r.x_gap_inf},
          {"epsilon_bound", s.epsilon_bound},
          {"termination", {{"criterion", ToString(s.criterion)},
                           {"iteration", s.result_iteration},
                           {"time", static_cast<double>(s.result_iteration) * r.spec.dynamics.dt}}},
          {"time_to_residual", ttr},
          {"iterations_to_residual", itr},
          {"wall_s", r.wall_s}};
}

// Per dynamics (and accounting mode), the run that reached 1e-3 in the fewest iterations; if
// none did, the one with the smallest final residual.
nlohmann::json TunedJson(const ExperimentResult& result) {
  std::map<std::string, const RunResult*> best;
  auto key_of = [](const RunResult* r) {
    const auto it = r->iterations_to_residual.find(1e-3);
    return std::make_pair(it == r->iterations_to_residual.end() ? INT64_MAX : it->second,
                          std::fabs(r->final_relative_residual));
  };
  for (const RunResult& r : result.runs) {
    const std::string name = fmt::format("{}/{}", ToString(r.summary.dynamics), ToString(r.summary.mode));
    if (!best.count(name) || key_of(&r) < key_of(best[name])) best[name] = &r;
  }
  nlohmann::json tuned = nlohmann::json::object();
  for (const auto& [name, r] : best) {
    nlohmann::json itr = nlohmann::json::object();
    for (double level : {1e-2, 1e-3, 1e-4, 1e-6}) {
      const auto it = r->iterations_to_residual.find(level);
      itr[LevelKey(level)] = it == r->iterations_to_residual.end() ? nlohmann::json(nullptr)
                                                                   : nlohmann::json(it->second);
    }
    tuned[name] = {{"label", r->spec.label}, {"params", ParamsJson(r->spec.dynamics)},
                   {"iterations_to_residual", itr},
                   {"final_relative_residual", r->final_relative_residual}};
  }
  return tuned;
}

// A PEV horizon's identity and what the centralised optimum plans for it.
nlohmann::json FleetJson(const SimConfig::FleetTag& h, const ExperimentResult& result) {
  const Problem& p = result.problem;
  const AgentMatrix& x = result.optimum.x_star;
  const int n = h.stations;
  double requested = 0.0, planned = 0.0, peak = 0.0;
  int active_stations = 0, binding_slots = 0;
  for (int i = 0; i < n; ++i) {
    const auto& c = std::get<PevStationCost>(p.costs[i]);
    bool any = false;
    for (int t = 0; t < p.slots; ++t) any = any || p.IsActive(i, t);
    for (const EnergyTarget& target : c.targets) {
      requested += target.energy_kwh;
      planned += target.energy_kwh - c.Shortfall(target, x.row(i).data(), p.ActiveRow(i));
    }
    active_stations += any;
  }
  for (int t = 0; t < p.slots; ++t) {
    double load = 0.0;
    for (int i = 0; i < n; ++i) load += x(i, t);
    peak = std::max(peak, load);
    binding_slots += x(n, t) < 1e-3 * std::max(std::fabs(p.b[t]), 1.0);  // s* ~ 0: P is used up
  }
  return {{"fleet_id", h.fleet_id}, {"horizon", h.horizon_id}, {"stations", n},
          {"active_stations", active_stations}, {"config_hash", fmt::format("{:016x}", h.config_hash)},
          {"available_kw_min", p.b.minCoeff()}, {"available_kw_max", p.b.maxCoeff()},
          {"energy_requested_kwh", requested}, {"energy_planned_kwh_star", planned},
          {"peak_charging_kw_star", peak}, {"capacity_binding_slots_star", binding_slots}};
}

}  // namespace

nlohmann::json SummaryJson(const SimConfig& config, const ExperimentResult& result) {
  nlohmann::json runs = nlohmann::json::array();
  for (const RunResult& r : result.runs) {
    nlohmann::json j = RunJson(r);
    j["final_residual"] = r.summary.cost - result.optimum.f_star;
    runs.push_back(j);
  }
  nlohmann::json summary = {{"seed", config.seed},
          {"agents", result.problem.agents()},
          {"slots", result.problem.slots},
          {"edges", result.graph.edges.size()},
          {"noise", {{"kind", ToString(config.noise.kind)}, {"std", config.noise.StdDev()}}},
          {"f_star", result.optimum.f_star},
          {"lambda_star", std::vector<double>(result.optimum.lambda_star.data(),
                                              result.optimum.lambda_star.data() +
                                                  result.optimum.lambda_star.size())},
          {"ipopt_status", ToString(result.optimum.status)},
          {"ipopt_solve_s", result.optimum.solve_s},
          {"ipopt_iterations", result.optimum.iterations},
          {"residual_definition", "relative residual = |F - F*| / |F*|"},
          {"runs", runs},
          {"tuned", TunedJson(result)}};
  if (config.fleet) summary["fleet"] = FleetJson(*config.fleet, result);
  return summary;
}

std::string TrajectoryCsv(const ExperimentResult& result) {
  std::string out = "dynamics,mode,iteration,time,residual,feasibility_error,spread,label,relative_residual,cost\n";
  for (const RunResult& r : result.runs)
    for (const TrajectoryRow& row : r.trajectory)
      out += fmt::format("{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g},{:.17g}\n",
                         ToString(r.summary.dynamics), ToString(r.summary.mode), row.iteration,
                         row.time, row.residual, row.balance_error, row.spread, CsvField(r.spec.label),
                         row.relative_residual, row.cost);
  return out;
}

std::string StatesCsv(const ExperimentResult& result) {
  std::string out = "label,iteration";
  for (int i = 0; i < result.problem.agents(); ++i) out += fmt::format(",x{}", i);
  out += "\n";
  for (const RunResult& r : result.runs)
    for (size_t k = 0; k < r.states.size(); ++k) {
      out += fmt::format("{},{}", CsvField(r.spec.label), r.state_iterations[k]);
      for (double v : r.states[k]) out += fmt::format(",{:.12g}", v);
      out += "\n";
    }
  return out;
}

void WriteSimOutputs(const SimConfig& config, const ExperimentResult& result,
                     const StagedOutputDir& out) {
  out.WriteFile("summary.json", SummaryJson(config, result).dump(2) + "\n");
  out.WriteFile("trajectory.csv", TrajectoryCsv(result));
  nlohmann::json problem = ProblemToJson(result.problem, result.graph);
  std::vector<std::vector<double>> x_star;
  for (int i = 0; i < result.problem.agents(); ++i)
    x_star.emplace_back(result.optimum.x_star.row(i).data(),
                        result.optimum.x_star.row(i).data() + result.problem.slots);
  problem["x_star"] = x_star;
  problem["f_star"] = result.optimum.f_star;
  out.WriteFile("problem.json", problem.dump(1) + "\n");
  if (!result.runs.empty() && !result.runs.front().states.empty())
    out.WriteFile("states.csv", StatesCsv(result));
}

}  // namespace pevsched
