#include "transport/fleet_key.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>

#include <sodium.h>

namespace pevsched {
namespace {

constexpr const char* kFormat = "pevsched-keys 2";
constexpr size_t kMaxFileBytes = size_t{64} << 20;  // a fleet of 10^5 stations is about 8 MB

KeyFileResult Fail(KeyFileStatus status, const std::string& path, const std::string& what) {
  KeyFileResult r;
  r.status = status;
  r.error = path + ": " + what;
  return r;
}

std::string Octal(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

template <size_t N>
std::string Hex(const std::array<uint8_t, N>& bytes) {
  std::string hex(2 * N + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), bytes.data(), N);
  hex.pop_back();
  return hex;
}

template <size_t N>
bool FromHex(const std::string& text, std::array<uint8_t, N>* out) {
  size_t len = 0;
  return text.size() == 2 * N &&
         sodium_hex2bin(out->data(), N, text.data(), text.size(), nullptr, &len, nullptr) == 0 && len == N;
}

// The whole file, if only its owner may read or write it and it is a regular file, no symlink.
KeyFileResult ReadPrivateFile(const std::string& path, std::string* text) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT)
      return Fail(KeyFileStatus::kMissing, path, "no key file (create the fleet's with: pev-keygen --stations N DIR)");
    return Fail(errno == ELOOP ? KeyFileStatus::kExposed : KeyFileStatus::kMissing, path,
                std::string("cannot open the key file: ") + std::strerror(errno));
  }
  struct stat st {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  bool read_ok = false;
  if (stat_ok && S_ISREG(st.st_mode) && (st.st_mode & 077) == 0 && static_cast<size_t>(st.st_size) <= kMaxFileBytes) {
    text->assign(static_cast<size_t>(st.st_size), '\0');
    read_ok = ::read(fd, text->data(), text->size()) == static_cast<ssize_t>(text->size());
  }
  ::close(fd);
  if (!stat_ok || !S_ISREG(st.st_mode)) return Fail(KeyFileStatus::kMalformed, path, "the key file is not a regular file");
  if ((st.st_mode & 077) != 0)
    return Fail(KeyFileStatus::kExposed, path,
                "the key file has mode " + Octal(st.st_mode) + ": others may read it; expected 0600 (chmod 600 " + path + ")");
  if (!read_ok) return Fail(KeyFileStatus::kMalformed, path, "cannot read the key file, or it is larger than 64 MB");
  KeyFileResult ok;
  ok.status = KeyFileStatus::kOk;
  return ok;
}

std::string Format(const PartyKeys& k) {
  std::ostringstream s;
  s << kFormat << "\nparty " << k.party << "\nstations " << k.stations << "\nepoch " << k.epoch
    << "\ngrid_public " << Hex(k.grid_public) << "\n";
  if (k.grid_secret) s << "grid_secret " << Hex(*k.grid_secret) << "\n";
  for (size_t i = 0; i < k.pair.size(); ++i)
    if (k.pair[i]) s << "pair " << i << " " << Hex(*k.pair[i]) << "\n";
  if (k.IsGrid()) {
    s << "revoked";
    for (int32_t id : k.revoked) s << " " << id;
    s << "\n";
  }
  return s.str();
}

// One line: false, with `what` set to what was expected, if it is not a line of the format.
bool ParseLine(const std::string& line, PartyKeys* k, std::string* what) {
  std::istringstream in(line);
  std::string key, hex;
  in >> key;
  long long a = 0;
  if (key == "party" || key == "stations" || key == "epoch") {
    if (!(in >> a) || a < 0 || a > 100000000) return *what = key + " expected a non-negative integer", false;
    if (key == "party") k->party = static_cast<int32_t>(a);
    else if (key == "stations") k->stations = static_cast<int32_t>(a);
    else k->epoch = static_cast<uint32_t>(a);
  } else if (key == "grid_public") {
    if (!(in >> hex) || !FromHex(hex, &k->grid_public)) return *what = "grid_public expected 64 hex digits", false;
  } else if (key == "grid_secret") {
    SignSecretKey s;
    if (!(in >> hex) || !FromHex(hex, &s)) return *what = "grid_secret expected 128 hex digits", false;
    k->grid_secret = s;
  } else if (key == "pair") {
    PairKey p;
    if (!(in >> a >> hex) || a < 0 || a > k->stations || (a == k->party && !k->IsGrid()) || !FromHex(hex, &p))
      return *what = "pair expected another party's id 0..stations (the grid: or its own) and 64 hex digits", false;
    k->pair[static_cast<size_t>(a)] = p;
  } else if (key == "revoked") {
    while (in >> a) k->revoked.push_back(static_cast<int32_t>(a));
    if (!in.eof()) return *what = "revoked expected station ids", false;
  } else {
    return *what = "unknown key '" + key + "' (expected party, stations, epoch, grid_public, grid_secret, pair, revoked)", false;
  }
  std::string extra;
  if (in >> extra) return *what = key + ": unexpected '" + extra + "' after the value", false;
  return true;
}

KeyFileResult Parse(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  KeyFileResult r;
  int no = 1;
  if (!std::getline(in, line) || line != kFormat)
    return Fail(KeyFileStatus::kMalformed, path + ":1", std::string("expected '") + kFormat + "' (a file written by pev-keygen)");
  std::string what;
  for (++no; std::getline(in, line); ++no) {
    if (line.rfind("pair ", 0) == 0 && r.keys.pair.empty()) r.keys.pair.resize(static_cast<size_t>(r.keys.stations) + 1);
    if (!ParseLine(line, &r.keys, &what)) return Fail(KeyFileStatus::kMalformed, path + ":" + std::to_string(no), what);
  }
  const PartyKeys& k = r.keys;
  if (k.stations < 1 || k.party > k.stations || k.grid_secret.has_value() != k.IsGrid() || k.pair.size() != static_cast<size_t>(k.stations) + 1)
    return Fail(KeyFileStatus::kMalformed, path, "expected party 0..stations, stations >= 1, pair lines, and grid_secret in the grid's file alone");
  r.status = KeyFileStatus::kOk;
  return r;
}

}  // namespace

const PairKey* PartyKeys::With(int32_t other) const {
  if (other < 0 || static_cast<size_t>(other) >= pair.size() || !pair[static_cast<size_t>(other)]) return nullptr;
  return &*pair[static_cast<size_t>(other)];
}

std::vector<PartyKeys> DealFleetKeys(int32_t stations, uint32_t epoch) {
  std::vector<PartyKeys> all(static_cast<size_t>(stations) + 1);
  SignPublicKey pk;
  SignSecretKey sk;
  if (!SodiumReady()) return {};
  crypto_sign_keypair(pk.data(), sk.data());
  for (int32_t p = 0; p <= stations; ++p) {
    PartyKeys& k = all[static_cast<size_t>(p)];
    k.party = p;
    k.stations = stations;
    k.epoch = epoch;
    k.grid_public = pk;
    k.pair.resize(all.size());
  }
  all.back().grid_secret = sk;
  sodium_memzero(sk.data(), sk.size());
  // The grid's key with itself: its own messages, checked by the benchmark, which holds its file.
  all.back().pair.back().emplace();
  randombytes_buf(all.back().pair.back()->data(), all.back().pair.back()->size());
  for (size_t a = 0; a < all.size(); ++a)
    for (size_t b = a + 1; b < all.size(); ++b) {
      PairKey key;
      randombytes_buf(key.data(), key.size());
      all[a].pair[b] = all[b].pair[a] = key;
    }
  return all;
}

const char* ToString(KeyFileStatus s) {
  switch (s) {
    case KeyFileStatus::kOk: return "ok";
    case KeyFileStatus::kMissing: return "missing";
    case KeyFileStatus::kExposed: return "exposed";
    case KeyFileStatus::kMalformed: return "malformed";
    case KeyFileStatus::kUnwritable: return "unwritable";
  }
  return "unknown";
}

KeyFileResult ReadPartyKeys(const std::string& path) {
  if (!SodiumReady()) return Fail(KeyFileStatus::kMalformed, path, "libsodium could not be initialised");
  std::string text;
  if (KeyFileResult r = ReadPrivateFile(path, &text); r.status != KeyFileStatus::kOk) return r;
  KeyFileResult r = Parse(path, text);
  sodium_memzero(text.data(), text.size());
  return r;
}

KeyFileResult WritePartyKeys(const std::string& path, const PartyKeys& keys, bool replace) {
  std::string text = Format(keys);
  const std::string target = replace ? path + ".tmp" : path;
  const int fd = ::open(target.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0)
    return Fail(KeyFileStatus::kUnwritable, target, std::string("cannot create the key file: ") + std::strerror(errno));
  bool ok = ::fchmod(fd, 0600) == 0 &&  // the umask cannot widen it, but be explicit
            ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  sodium_memzero(text.data(), text.size());
  if (ok && replace) ok = ::rename(target.c_str(), path.c_str()) == 0;
  if (!ok) {
    ::unlink(target.c_str());
    return Fail(KeyFileStatus::kUnwritable, path, "cannot write the key file");
  }
  KeyFileResult r;
  r.status = KeyFileStatus::kOk;
  r.keys = keys;
  return r;
}

std::string PartyKeyFile(const std::string& dir, int32_t party, int32_t stations) {
  const std::string name = party == stations ? "grid.key" : "station_" + std::to_string(party) + ".key";
  return (std::filesystem::path(dir) / name).string();
}

KeyFileResult WriteFleetKeyDir(const std::string& dir, int32_t stations, uint32_t epoch) {
  if (stations < 1 || stations > 100000) return Fail(KeyFileStatus::kUnwritable, dir, "expected 1..100000 stations");
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
    return Fail(KeyFileStatus::kUnwritable, dir, std::string("cannot create the key directory: ") + std::strerror(errno));
  for (int32_t p = 0; p <= stations; ++p)
    if (std::filesystem::exists(PartyKeyFile(dir, p, stations)))
      return Fail(KeyFileStatus::kUnwritable, PartyKeyFile(dir, p, stations), "exists: pev-keygen never replaces a key file");
  std::vector<PartyKeys> all = DealFleetKeys(stations, epoch);
  if (all.empty()) return Fail(KeyFileStatus::kUnwritable, dir, "libsodium could not be initialised");
  for (const PartyKeys& k : all)
    if (KeyFileResult r = WritePartyKeys(PartyKeyFile(dir, k.party, stations), k); r.status != KeyFileStatus::kOk) return r;
  KeyFileResult r;
  r.status = KeyFileStatus::kOk;
  r.keys = std::move(all.back());
  return r;
}

KeyFileResult RevokeStation(const std::string& grid_file, int32_t station) {
  KeyFileResult r = ReadPartyKeys(grid_file);
  if (r.status != KeyFileStatus::kOk) return r;
  if (!r.keys.IsGrid()) return Fail(KeyFileStatus::kMalformed, grid_file, "expected the grid's key file (grid.key)");
  if (station < 0 || station >= r.keys.stations)
    return Fail(KeyFileStatus::kMalformed, grid_file, "--revoke expected a station 0.." + std::to_string(r.keys.stations - 1));
  std::vector<int32_t>& ids = r.keys.revoked;
  if (std::find(ids.begin(), ids.end(), station) == ids.end()) ids.push_back(station);
  std::sort(ids.begin(), ids.end());
  return WritePartyKeys(grid_file, r.keys, true);
}

}  // namespace pevsched
