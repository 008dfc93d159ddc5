// The scenario CSV reader (pev-scenario's output, fleet.sessions_file) on arbitrary text: a
// bad file is a ConfigError naming the line, anything else escaping is a finding. What it
// accepts is written back and read again to the same sessions.
#include <cstdio>
#include <string>

#include "config/config_error.hpp"
#include "fuzz_util.hpp"
#include "charging/scenario/session_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const int stations : {0, 40}) {
    std::vector<Session> sessions;
    try {
      sessions = ParseSessionsCsv(text, "fuzz.csv", stations);
    } catch (const ConfigError&) {
      continue;
    }
    // Outside the try: failing to read back what SessionsCsv wrote is a finding.
    const std::string again = SessionsCsv(sessions, {});
    std::vector<Session> reread;
    try {
      reread = ParseSessionsCsv(again, "again.csv", stations);
    } catch (const ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      fuzz::Check(false, "written sessions read back");
    }
    fuzz::Check(SessionsCsv(reread, {}) == again, "written sessions read back the same");
  }
  return 0;
}
