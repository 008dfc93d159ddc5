// A station's MPC state file (STATE/station_I.json) on arbitrary text: a corrupt file is a
// ConfigError naming it (exit 2), anything else escaping is a finding. What it accepts is
// usable: the plan lookups the station runs on it do not crash.
#include <string>

#include "config/config_error.hpp"
#include "fuzz_util.hpp"
#include "config/json_file.hpp"
#include "charging/state/station_state.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  // Station 3 of a small scenario (session fields: station, arrival, departure, energy,
  // battery, EV power, id), so the physical checks have sessions to check against.
  static const std::vector<Session> sessions = {{0, 0, 4, 5.0, 40.0, 11.0, "a"}, {3, 2, 6, 5.0, 40.0, 7.4, "b"},
                                                {3, 7, 10, 20.0, 60.0, 11.0, "c"}};
  static const StationSpec spec;
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const StationState s = ParseStationState(JsonFile::Parse(std::move(text), "station_3.json"), 3, sessions, spec);
    for (const auto& [k, slot] : s.committed) (void)s.PlanBefore(k).PowerAt(k);
    (void)s.PlanBefore(0).PowerAt(0);
  } catch (const ConfigError&) {
  }
  return 0;
}
