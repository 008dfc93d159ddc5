// fuzz_make_seeds DIR: real inputs for the harnesses, written by the project's own writers:
// every message type encoded (transport/messages.hpp's fully populated examples, horizon_t
// also with an OpenADR 3 signal record), a log of
// them, a small coherent horizon log (announcement, problems, gradients, benchmark, plan) as
// pev-gap reads it, and a station state file written by SaveStationState.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "charging/state/station_state.hpp"
#include "transport/event_log.hpp"
#include "transport/messages.hpp"

namespace fs = std::filesystem;
using namespace pevsched;
using namespace pevsched::testing;

namespace {

void WriteFile(const fs::path& dir, const std::string& name, const std::vector<uint8_t>& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// messages/<type>/ for the decoders; messages/inbox/ with fuzz_inbox's channel byte in front
// (its order: horizon, problem, gradient, flux, allocation, plan, benchmark; -1: none).
// `name` names the seed file (several seeds of one type).
template <class T>
void PutAs(const fs::path& root, const std::string& type, const std::string& name, const T& msg, int inbox_channel) {
  const std::vector<uint8_t> bytes = Encode(msg);
  WriteFile(root / "messages" / type, name + ".bin", bytes);
  if (inbox_channel < 0) return;
  std::vector<uint8_t> with_channel = {static_cast<uint8_t>(inbox_channel)};
  with_channel.insert(with_channel.end(), bytes.begin(), bytes.end());
  WriteFile(root / "messages" / "inbox", name + ".bin", with_channel);
}
template <class T>
void Put(const fs::path& root, const std::string& type, const T& msg, int inbox_channel) {
  PutAs(root, type, type, msg, inbox_channel);
}

template <class T>
void Log(LogWriter& w, const std::string& channel, int64_t t, const T& msg) {
  const std::vector<uint8_t> bytes = Encode(msg);
  w.Write(channel, t, bytes.data(), bytes.size());
}

// Station 0 and the grid agent 1 over T = 4 slots, 6 iterations, committed.
void HorizonLog(const fs::path& path) {
  LogWriter w(path.string());
  const int T = 4;
  pev::horizon_t h = MakeHorizon();
  h.header = Header(1, 0, 0);
  h.slots = T;
  h.available_kw = Ramp(T, 50.0);
  h.stations = 1;
  h.present = {1};
  Log(w, "PEV_HORIZON", 1000, h);
  for (int id = 0; id < 2; ++id) {
    pev::agent_problem_t p = MakeAgentProblem();
    p.header = Header(id, 0, 0);
    p.family = id == 0 ? pev::agent_problem_t::FAMILY_STATION : pev::agent_problem_t::FAMILY_GRID;
    p.slots = T;
    p.a = 1.0;
    p.active = {1, 1, 1, 1};
    p.x0 = id == 0 ? std::vector<double>(T, 0.0) : h.available_kw;
    p.price_per_kwh = Ramp(T, 0.2);
    p.num_targets = 1;
    p.target_from_slot = {0};
    p.target_to_slot = {T};
    p.target_energy_kwh = {10.0};
    p.target_p_max_kw = {11.0};
    p.target_value_per_kwh = {1.0};
    Log(w, "PEV_PROBLEM", 2000 + id, p);
  }
  pev::benchmark_t b = MakeBenchmark();
  b.slots = T;
  b.agents = 2;
  b.x_star = Grid(2, T, 5.0);
  b.lambda_star = Ramp(T, 0.1);
  Log(w, "PEV_BENCHMARK", 3000, b);
  for (int k = 0; k < 6; ++k)
    for (int id = 0; id < 2; ++id) {
      pev::gradient_t g = MakeGradient(id, k, k);
      g.header.fleet_id = 7;
      g.slots = T;
      g.num_active = T;
      g.z = Ramp(T, 0.1 * k);
      g.x = Ramp(T, id == 0 ? k : 50.0 - k);
      g.num_spread = 0;
      g.spread_hi.clear();
      g.spread_lo.clear();
      g.num_echoes = 0;
      g.echo_owner.clear();
      g.echo_applied.clear();
      g.finished = (id == 1 && k == 5) ? pev::gradient_t::FINISH_HERE : pev::gradient_t::GOING_ON;
      g.criterion = g.finished ? "iteration_budget" : "";
      Log(w, "PEV_GRADIENT", 4000 + 10 * k + id, g);
    }
  pev::plan_t plan = MakePlan();
  plan.slots = T;
  plan.stations = 1;
  plan.x = Grid(1, T, 5.0);
  plan.s = Ramp(T, 45.0);
  Log(w, "PEV_PLAN", 5000, plan);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const fs::path root = argv[1];
  Put(root, "header_t", Header(1, 2, 3), -1);
  Put(root, "horizon_t", MakeHorizon(), 0);
  PutAs(root, "horizon_t", "horizon_t_signalled", MakeSignalledHorizon(), 0);
  Put(root, "agent_problem_t", MakeAgentProblem(), 1);
  Put(root, "gradient_t", MakeGradient(), 2);
  Put(root, "flux_t", MakeFlux(), 3);
  Put(root, "allocation_t", MakeAllocation(), 4);
  Put(root, "plan_t", MakePlan(), 5);
  Put(root, "benchmark_t", MakeBenchmark(), 6);
  fs::create_directories(root / "logs");
  {
    LogWriter w((root / "logs" / "every_type.lcmlog").string());
    Log(w, "PEV_HORIZON", 1, MakeHorizon());
    Log(w, "PEV_PROBLEM", 2, MakeAgentProblem());
    Log(w, "PEV_GRADIENT", 3, MakeGradient());
    Log(w, "PEV_FLUX", 4, MakeFlux());
    Log(w, "PEV_ALLOCATION", 5, MakeAllocation());
    Log(w, "PEV_PLAN", 6, MakePlan());
    Log(w, "PEV_BENCHMARK", 7, MakeBenchmark());
    Log(w, "PEV_HORIZON", 8, MakeSignalledHorizon());
  }
  HorizonLog(root / "logs" / "horizon.lcmlog");
  StationState s;
  s.station = 3;
  s.committed[64] = {0, 7.5, 1.78, "plan"};
  s.committed[65] = {-1, 0.0, 0.0, "fallback"};
  s.CommitPlan(64, {7.5, 7.5, 3.0, 0.0});
  s.CommitPlan(65, {7.0, 2.5, 0.0});
  SaveStationState((root / "state").string(), s);
  return 0;
}
