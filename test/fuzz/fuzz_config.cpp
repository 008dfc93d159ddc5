// The YAML config loader with its validation, on arbitrary text: a fleet config (with a
// `fleet:` section) or a pev-sim config. Bad input must end in ConfigError (the tools' exit 2,
// naming file, line and key); any other exception escaping is a finding (the tools would exit
// 1, "run failure", for a config typo), and libFuzzer reports it as a crash.
#include <string>
#include <vector>

#include "config/config_node.hpp"
#include "config/sim_config.hpp"
#include "fuzz_util.hpp"
#include "charging/config/fleet_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  std::string text(reinterpret_cast<const char*>(data), size);
  // An optional first line "#set key=value" is applied as a --set override, so the override
  // parser is fuzzed too.
  std::vector<std::string> overrides;
  if (text.rfind("#set ", 0) == 0) {
    const size_t eol = text.find('\n');
    overrides.push_back(text.substr(5, eol == std::string::npos ? std::string::npos : eol - 5));
  }
  try {
    const ConfigNode root = ConfigNode::Parse(text, "fuzz.yaml", overrides);
    if (root.Has("fleet")) {
      // Hash and relative paths come from the file name: the shipped fleet config.
      const FleetConfig c = ReadFleetConfig(root, PEV_FUZZ_FLEET_CONFIG);
      std::string why;
      (void)c.IsValid(&why);
    } else {
      (void)ReadSimConfig(root);
    }
  } catch (const ConfigError&) {
  }
  return 0;
}
