#include "fleet/grid_session.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <vector>

#include "fleet/grid_phases.hpp"
#include "fleet/grid_summary.hpp"
#include "protocol/problem_messages.hpp"
#include "io/output_dir.hpp"
#include "charging/horizon/fleet_builder.hpp"

namespace pevsched {

nlohmann::json PlanJson(const FleetHorizon& h, const PlanResult& plan) {
  std::vector<std::vector<double>> x;
  for (int i = 0; i < h.stations; ++i) x.emplace_back(plan.x.row(i).data(), plan.x.row(i).data() + h.problem.slots);
  nlohmann::json j = {{"horizon", h.horizon_id}, {"committed", plan.committed}, {"reason", plan.reason},
          {"balance_error_rel", plan.balance_error_rel}, {"projection_kw", plan.projection_kw},
          {"projection_total_kw", plan.projection_total_kw}, {"x_kw", x},
          {"s_kw", std::vector<double>(plan.x.row(h.stations).data(), plan.x.row(h.stations).data() + h.problem.slots)},
          {"available_kw", std::vector<double>(h.problem.b.data(), h.problem.b.data() + h.problem.slots)},
          {"missing_stations", plan.missing}};
  if (!h.cap_source.empty()) j["signal"] = HorizonSignalJson(h);  // grid.signals: openadr3
  return j;
}

namespace {

// OUT/plan.json, and on commit the MPC state STATE/grid.json (the plan in force for slot k: a
// failed horizon leaves the previous file).
void WritePlanFiles(const FleetHorizon& h, const PlanResult& plan, const GridSessionOptions& options) {
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    WriteFileAtomic(std::filesystem::path(options.out_dir) / "plan.json", PlanJson(h, plan).dump(1) + "\n");
  }
  if (plan.committed) {
    std::filesystem::create_directories(options.state_dir);
    WriteFileAtomic(std::filesystem::path(options.state_dir) / "grid.json", PlanJson(h, plan).dump(1) + "\n");
  }
}

}  // namespace

GridReport RunGridSession(const FleetProcess& fp, Bus& bus, const GridSessionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  GridContext g(fp, bus);
  GridReport report;
  const std::optional<pev::horizon_t> announced = AnnounceHorizon(g);
  if (!announced) {
    std::cerr << "pev-grid: no station answered horizon " << g.h.horizon_id << "\n";
    report.Close(ServiceExit::kNoHorizon, g.inbox);
    return report;
  }
  const std::vector<int8_t> present = Participants(*announced);
  NegotiationAgent agent(g.h, g.h.stations, bus, g.inbox, g.publisher, fp.channels, fp.negotiation);
  report.negotiation = agent.Run(present);  // Negotiate: the grid agent until the fleet decides
  report.negotiated = true;
  const double negotiate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.plan = CollectAllocations(g, agent, present, report.negotiation);
  CommitPlan(g, report.plan, report.negotiation.iterations, options.benchmark_wait_ms);
  const auto& benchmark = g.inbox.Benchmark();
  report.summary = SummariseGrid(g.h, report.negotiation, report.plan, negotiate_s, benchmark ? &*benchmark : nullptr);
  report.stats = report.summary.ToJson();
  WritePlanFiles(g.h, report.plan, options);
  WriteServiceStats(options.out_dir, "grid", g.inbox, report.stats.dump());
  report.Close(static_cast<ServiceExit>(report.summary.exit_code), g.inbox);
  return report;
}

}  // namespace pevsched
