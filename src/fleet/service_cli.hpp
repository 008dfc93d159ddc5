#pragma once
// The command line every fleet service shares (docs/fleet.md "Fleet (one horizon over LCM)"), and the one place that turns
// exceptions into documented exit codes.
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "config/config_error.hpp"
#include "fleet/fleet_auth.hpp"
#include "fleet/fleet_process.hpp"

namespace pevsched {

struct ServiceArgs {
  std::string config, state_dir = "state", out_dir, lcm_url, key_file;
  std::vector<std::string> overrides;
  int64_t horizon = -1;
  double loss = -1.0;
  int64_t loss_seed = -1;
  int round_timeout_ms = 0;
};

// --config, --horizon, --state, --out, --set, --lcm-url, --key; and for the negotiating services
// --loss, --loss-seed, --round-timeout-ms.
inline void AddServiceOptions(CLI::App& app, ServiceArgs* a, bool negotiates) {
  app.add_option("--config", a->config, "fleet config (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--horizon", a->horizon, "horizon k (first slot; default: the config's fleet.horizon)");
  app.add_option("--state", a->state_dir, "state directory (station_<i>.json, grid.json)");
  app.add_option("--out", a->out_dir, "write statistics (and the grid's plan.json) here");
  app.add_option("--set", a->overrides, "override a config key: key.path=value (repeatable)");
  app.add_option("--lcm-url", a->lcm_url, "LCM URL (default: config, then LCM_DEFAULT_URL)");
  app.add_option("--key", a->key_file, "this party's key file (default: its file in security.key_dir, else in STATE/keys)");
  if (!negotiates) return;
  app.add_option("--loss", a->loss, "inject seeded receive-path loss with this probability");
  app.add_option("--loss-seed", a->loss_seed, "seed of the injected loss");
  app.add_option("--round-timeout-ms", a->round_timeout_ms, "wait this long for one round's messages");
}

// Loads horizon k and applies the command line's transport and negotiation settings.
inline FleetProcess LoadService(const ServiceArgs& a) {
  FleetProcess fp = LoadFleetProcess(a.config, a.overrides, a.horizon, a.state_dir);
  if (!a.lcm_url.empty()) fp.lcm_url = a.lcm_url;
  if (a.loss >= 0.0) fp.negotiation.loss_probability = a.loss;
  if (a.loss_seed >= 0) fp.negotiation.loss_seed = static_cast<uint64_t>(a.loss_seed);
  if (a.round_timeout_ms > 0) fp.negotiation.round_timeout_ms = a.round_timeout_ms;
  if (std::string error; !fp.negotiation.IsValid(&error))
    throw ConfigError("command line", 0, "--loss/--round-timeout-ms", error);
  return fp;
}

// This party's key file, read when the service is about to open its bus (not for --describe).
inline void LoadServiceKey(const ServiceArgs& a, FleetProcess* fp, int32_t party) {
  fp->keys = LoadPartyKeys(*fp, party, a.state_dir, a.key_file);
}

// Parses, then runs `body`: bad input exits 2, any other exception 1.
template <class Body>
int RunService(const char* name, CLI::App& app, int argc, char** argv, Body body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : ExitWith(ServiceExit::kBadInput);
  }
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return ExitWith(ServiceExit::kBadInput);
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return ExitWith(ServiceExit::kFailure);
  }
}

}  // namespace pevsched
