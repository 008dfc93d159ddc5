// A station's MPC state file (STATE/station_I.json) on arbitrary text: a corrupt file is a
// ConfigError naming it (exit 2), anything else escaping is a finding. What it accepts is
// usable: the plan lookups the station runs on it do not crash.
#include <string>

#include "config/config_error.hpp"
#include "fuzz_util.hpp"
#include "pev/state/station_state.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const StationState s = ParseStationState(text, "station_3.json", 3);
    for (const auto& [k, slot] : s.committed) (void)s.PlanBefore(k).PowerAt(k);
    (void)s.PlanBefore(0).PowerAt(0);
  } catch (const ConfigError&) {
  }
  return 0;
}
