// pev-keygen: writes a fleet's key files (docs/security.md "Keys"): one per station and one
// for the grid, each holding only what that party needs, mode 0600 in a directory of mode
// 0700. Never replaces a key file. --check reads one; --revoke adds a station to the grid
// file's revocation list. Exit 0, or 2 with the reason (a file exists, a bad flag, ...).
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "transport/fleet_key.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pev-keygen: write a fleet's key files (one per station, one for the grid)"};
  std::string path;
  int stations = 0, revoke = -1;
  uint32_t epoch = 1;
  bool check = false;
  app.add_option("PATH", path, "the key directory to write (e.g. STATE/keys), or with --check/--revoke a key file")
      ->required();
  app.add_option("--stations", stations, "write the files of this many stations and the grid")->check(CLI::Range(1, 100000));
  app.add_option("--epoch", epoch, "the key epoch (raise it when rotating: files of another epoch are refused)")
      ->check(CLI::Range(1u, 100000000u));
  app.add_flag("--check", check, "only check that PATH is a usable key file (mode 0600, the format)");
  app.add_option("--revoke", revoke, "add this station to the revocation list of PATH, the grid's key file")
      ->check(CLI::Range(0, 99999));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  using namespace pevsched;
  if (static_cast<int>(check) + (revoke >= 0) + (stations > 0) != 1) {
    std::cerr << "pev-keygen: expected exactly one of --stations N, --check or --revoke ID\n";
    return 2;
  }
  const KeyFileResult r = check         ? ReadPartyKeys(path)
                          : revoke >= 0 ? RevokeStation(path, revoke)
                                        : WriteFleetKeyDir(path, stations, epoch);
  if (r.status != KeyFileStatus::kOk) {
    std::cerr << "pev-keygen: " << r.error << "\n";
    return 2;
  }
  if (stations > 0)
    std::cerr << "pev-keygen: wrote " << path << "/grid.key and station_0.key.." << "station_" << stations - 1
              << ".key (mode 0600, epoch " << epoch << ")\n";
  if (revoke >= 0) std::cerr << "pev-keygen: " << path << " now revokes station " << revoke << "\n";
  return 0;
}
