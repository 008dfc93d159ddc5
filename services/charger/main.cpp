// pev-charger: the central system (OCPP 1.6J and 2.0.1) one station's charger connects to. It
// runs for days beside the per-horizon pev-station: sessions from the charger go into
// STATE_DIR/charger_<station>.json, each commit in STATE_DIR/commit_<station>.json goes to the
// charger as a TxProfile (docs/ocpp.md "pev-charger").
#include <iostream>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <CLI/CLI.hpp>

#include "charger/charger_config.hpp"
#include "charger/commit_file.hpp"
#include "charger/endpoint.hpp"
#include "config/config_error.hpp"

using namespace pevsched;

int main(int argc, char** argv) {
  CLI::App app{"pev-charger: one station's OCPP 1.6J / 2.0.1 central system"};
  std::string config_file, state_dir, commit_file;
  std::vector<std::string> overrides;
  bool describe = false, allow_insecure = false;
  app.add_option("--config", config_file, "YAML file with an ocpp: section (docs/config.md \"ocpp keys\")")->required();
  app.add_option("--state-dir", state_dir, "where charger_<station>.json and its counters live");
  app.add_option("--commit", commit_file, "the commit file to poll (default STATE_DIR/commit_<station>.json)");
  app.add_option("--set", overrides, "override a config key: ocpp.port=9000");
  app.add_flag("--describe", describe, "print the settings it would run with, as JSON, and exit");
  app.add_flag("--allow-insecure", allow_insecure, "allow security profile 1 (no TLS) off loopback");
  CLI11_PARSE(app, argc, argv);
  try {
    const charger::OcppConfig config = charger::LoadOcppConfig(ConfigNode::Load(config_file, overrides), allow_insecure);
    if (describe) {
      std::cout << charger::Describe(config).dump(2) << "\n";
      return 0;
    }
    if (state_dir.empty()) throw ConfigError("--state-dir", 0, "state-dir", "a directory (required unless --describe)");
    if (commit_file.empty()) commit_file = charger::CommitPath(state_dir, config.station);
    boost::asio::io_context io;
    charger::Endpoint endpoint(io, config, {state_dir, commit_file});
    endpoint.Start();
    std::cerr << "pev-charger: listening on " << config.listen_address << ":" << endpoint.port() << " for "
              << config.charge_point_id << " (security profile " << config.security_profile << ")\n";
    boost::asio::signal_set stop(io, SIGINT, SIGTERM);
    stop.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
    io.run();
    endpoint.Flush();
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << "pev-charger: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pev-charger: " << e.what() << "\n";
    return 1;
  }
}
