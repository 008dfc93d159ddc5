#pragma once
// An intruder on a fleet's udpm groups without the fleet key (docs/security.md "Security"): it joins the
// grid agent's gradient group, which every station joins, and once per fleet iteration it heard
// sends foreign traffic (another fleet, another horizon, an unknown sender, a stale iteration, a
// NaN payload, undecodable bytes). With `replay` it also forges the grid's next decision and,
// now and then, a commit of kIntruderPlanKw everywhere, and sends back sealed messages it heard:
// those of the iteration before (this run: `replayed`) and, on a day, random ones recorded in
// earlier runs (another run nonce). With a stolen station's key file it is an insider, and also
// tries to announce, commit and speak as another station (IntruderOptions::stolen). Used by
// FleetProperty5 and FleetInsider (in a thread) and by pev-intruder (tools/chaos_day.py runs it
// all day).
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "transport/fleet_key.hpp"

namespace pevsched {

// The power of every cell of the forged commit: a value no real plan is expected to hold, so a
// committed slot equal to it would show the forgery got through.
inline constexpr double kIntruderPlanKw = 10.987654321;

struct IntruderOptions {
  std::string url;   // the fleet's udpm URL (its base port), as the services get it
  int stations = 0;  // n: the grid agent is agent n
  bool replay = false;
  uint32_t seed = 5;
  int archive = 4096;  // sealed messages of earlier runs kept for replay
  // An insider: one station's stolen key file. Each burst then also signs an announcement and
  // a commit as the grid with a key of its own making, tags a commit as itself, and tags a
  // gradient and a flux as the next station (far-ahead sequence numbers) with its own keys.
  std::optional<PartyKeys> stolen = std::nullopt;
  // With `stolen`: also a gradient (on its neighbours' group) and a message on the problem
  // channel (on the home group, which the grid hears) as that station itself each burst:
  // what a revoked station's files would still seal, to be refused by name.
  bool speak_as_itself = false;
};

struct IntruderStats {
  int64_t runs_heard = 0;         // distinct runs (nonces, or horizons without auth) heard
  int64_t bursts = 0;             // fleet iterations it answered
  int64_t forged = 0;             // decodable forgeries (gradients and plans)
  int64_t junk = 0;               // undecodable datagrams
  int64_t replayed_this_run = 0;  // sealed messages of the run in progress, sent again
  int64_t replayed_earlier = 0;   // sealed messages of earlier runs, sent again
  int64_t plans_forged = 0;
  int64_t insider_forged = 0;     // sealed with the stolen file, as someone it is not
};

// Runs until `stop`; false (and nothing sent) if the URL is not a udpm fleet URL.
bool RunIntruder(const IntruderOptions& options, const std::atomic<bool>& stop, IntruderStats* stats);

}  // namespace pevsched
