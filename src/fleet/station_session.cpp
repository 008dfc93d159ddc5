#include "fleet/station_session.hpp"

#include <iostream>

#include <fmt/format.h>

#include "fleet/station_phases.hpp"

namespace pevsched {

StationReport RunStationSession(FleetProcess fp, Bus& bus, const StationSessionOptions& options) {
  StationContext s(fp, bus, options.station);
  StationReport report;
  auto finish = [&](ServiceExit code) {
    report.Close(code, s.inbox);
    return report;
  };
  const std::optional<pev::horizon_t> start = AwaitStart(s);
  if (!start) {
    std::cerr << "pev-station " << s.self << ": horizon " << s.h.horizon_id << " never started\n";
    return finish(ServiceExit::kNoHorizon);
  }
  if (const ServiceExit admitted = Admission(s, *start); admitted != ServiceExit::kOk) return finish(admitted);
  const std::vector<int8_t> present = Participants(*start);
  NegotiationAgent agent(s.h, s.self, bus, s.inbox, s.publisher, fp.channels, fp.negotiation);
  report.negotiation = agent.Run(present);
  report.negotiated = true;
  const NegotiationResult& r = report.negotiation;
  const bool got_plan = AwaitPlan(s, AllocationMessage(r, s.h.problem.slots), r.iterations);
  const ServiceExit code = StationExit(s, got_plan, r);
  nlohmann::json& stats = report.stats;
  stats = {{"station", s.self}, {"iterations", r.iterations},
           {"termination", r.criterion}, {"grid_heard", r.grid_heard},
           {"stalls", r.stalls}, {"skipped_iterations", r.skipped}, {"repeats", r.repeats},
           {"timed_out_rounds", r.timed_out_rounds},
           {"plan_received", got_plan}, {"signal_adopted_slots", s.signal_adopted_slots}};
  ApplySlot(s, options.state_dir, code == ServiceExit::kOk, &stats);
  stats["exit_code"] = static_cast<int>(code);
  WriteServiceStats(options.out_dir, fmt::format("station_{}", s.self), s.inbox, stats.dump());
  return finish(code);
}

}  // namespace pevsched
