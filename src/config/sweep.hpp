#pragma once
// Parameter sweeps: a run entry with `sweep: {key: [v1, v2, ...], ...}`, or pev-sim's
// `--sweep key=v1,v2,...` applied to every run, becomes one run per combination (the cartesian
// product), labelled with its parameters. Keys are run keys (dt, mu1, mu2_clip, step_grow, ...).
#include <string>
#include <vector>

#include "config/config_node.hpp"

namespace pevsched {

// Rewrites root["runs"] in place. Throws ConfigError on a malformed sweep.
void ExpandSweeps(const ConfigNode& root, const std::vector<std::string>& cli_sweeps);

}  // namespace pevsched
