#pragma once
// Each party's key file (docs/security.md "Keys"): what one station, or the grid, needs to
// authenticate, and nothing another party's secrets. pev-keygen writes one directory per fleet:
//   grid.key       the grid's Ed25519 signing key, its pairwise key with every station (and
//                  one with itself, for the benchmark), the revocation list
//   station_I.key  station I's pairwise keys (one per other party, each shared with that party
//                  alone) and the grid's public key
// Every file: the key epoch and the fleet's size. Text, a key and its value a line, in a file
// only its owner may read (mode 0600), in a directory of mode 0700.
#include <optional>
#include <string>
#include <vector>

#include "transport/auth_envelope.hpp"

namespace pevsched {

struct PartyKeys {
  int32_t party = 0;     // a station 0..n-1, or n: the grid
  int32_t stations = 0;  // n
  uint32_t epoch = 1;    // the issue: messages sealed under another epoch's files are refused
  SignPublicKey grid_public{};
  std::optional<SignSecretKey> grid_secret;  // the grid's file only
  // Index: the other party 0..n. None with ourselves, but for the grid: its own messages are
  // for the benchmark too, which holds the grid's file.
  std::vector<std::optional<PairKey>> pair;
  std::vector<int32_t> revoked;              // the grid's file only: station ids it refuses

  bool IsGrid() const { return party == stations; }
  // The key shared with `other`, or nullptr (ourselves, outside the fleet, not held).
  const PairKey* With(int32_t other) const;
};

// Fresh keys for n stations and the grid, every pairwise key drawn at random: entry i is party i's.
std::vector<PartyKeys> DealFleetKeys(int32_t stations, uint32_t epoch);

enum class KeyFileStatus { kOk, kMissing, kExposed, kMalformed, kUnwritable };
const char* ToString(KeyFileStatus status);

struct KeyFileResult {
  KeyFileStatus status = KeyFileStatus::kMissing;
  std::string error;  // what is wrong and how to fix it, naming the file (and line)
  PartyKeys keys;
};

// Refuses a file that group or others can read or write, a symlink, or anything but the format.
KeyFileResult ReadPartyKeys(const std::string& path);
// A new file of mode 0600; never replaces an existing one (`replace`: atomically, by rename).
KeyFileResult WritePartyKeys(const std::string& path, const PartyKeys& keys, bool replace = false);
// The file name of `party` in a key directory: station_I.key or grid.key.
std::string PartyKeyFile(const std::string& dir, int32_t party, int32_t stations);
// pev-keygen: a new directory (mode 0700) of n + 1 files; refuses one that has any of them.
KeyFileResult WriteFleetKeyDir(const std::string& dir, int32_t stations, uint32_t epoch);
// pev-keygen --revoke: adds `station` to the grid file's revocation list (rewritten by rename).
KeyFileResult RevokeStation(const std::string& grid_file, int32_t station);

}  // namespace pevsched
