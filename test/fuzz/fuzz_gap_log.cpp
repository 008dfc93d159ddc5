// pev-gap's whole analysis (collect, analyse, every output) on arbitrary log bytes, with small
// limits so hostile sizes are reached quickly: no crash, no hang, output bounded by the input.
#include "fuzz_util.hpp"
#include "gap/gap_analysis.hpp"
#include "gap/log_collector.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const std::string& path = fuzz::WriteScratch(data, size, ".lcmlog");
  GapLimits limits;
  limits.max_agents = 64;
  limits.max_slots = 128;
  CollectedLog log;
  std::string error;
  fuzz::Check(CollectLog(path, &log, &error, limits), "the scratch log opens");
  GapOptions options;
  options.dt = 0.01;
  options.max_degree = 3;
  GapReport report;
  fuzz::Check(AnalyseLog(path, log, options, limits, &report, &error), "the scratch log opens again");
  const std::string gap = GapCsv(report), states = StatesCsv(report, options.station);
  const std::string summary = GapSummary(report).dump(1, ' ', false, nlohmann::json::error_handler_t::replace);
  // Every row and every states line comes from at least one event of the log.
  fuzz::Check(gap.size() + states.size() <= 4096 + 64 * size, "output grows with the log");
  return 0;
}
