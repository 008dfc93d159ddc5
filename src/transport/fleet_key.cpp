#include "transport/fleet_key.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include <sodium.h>

namespace pevsched {
namespace {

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

}  // namespace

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

KeyFileResult ReadFleetSecret(const std::string& path) {
  if (!SodiumReady()) return Fail(KeyFileStatus::kMalformed, path, "libsodium could not be initialised");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT)
      return Fail(KeyFileStatus::kMissing, path, "no fleet key (create one with: pev-keygen " + path + ")");
    return Fail(errno == ELOOP ? KeyFileStatus::kExposed : KeyFileStatus::kMissing, path,
                std::string("cannot open the fleet key: ") + std::strerror(errno));
  }
  struct stat st {};
  std::string text(130, '\0');
  ssize_t got = -1;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && (st.st_mode & 077) == 0)
    got = ::read(fd, text.data(), text.size());
  ::close(fd);
  if (!S_ISREG(st.st_mode)) return Fail(KeyFileStatus::kMalformed, path, "the fleet key is not a regular file");
  if ((st.st_mode & 077) != 0)
    return Fail(KeyFileStatus::kExposed, path,
                "the fleet key has mode " + Octal(st.st_mode) + ": others may read it; expected 0600 (chmod 600 " + path + ")");
  if (got < 0) return Fail(KeyFileStatus::kMissing, path, std::string("cannot read the fleet key: ") + std::strerror(errno));
  text.resize(static_cast<size_t>(got));
  if (!text.empty() && text.back() == '\n') text.pop_back();
  KeyFileResult r;
  size_t bin_len = 0;
  if (text.size() != 2 * kFleetSecretBytes ||
      sodium_hex2bin(r.secret.data(), r.secret.size(), text.data(), text.size(), nullptr, &bin_len, nullptr) != 0 ||
      bin_len != kFleetSecretBytes)
    return Fail(KeyFileStatus::kMalformed, path, "expected 64 hex digits (a key written by pev-keygen)");
  r.status = KeyFileStatus::kOk;
  return r;
}

KeyFileResult WriteFleetSecret(const std::string& path) {
  if (!SodiumReady()) return Fail(KeyFileStatus::kUnwritable, path, "libsodium could not be initialised");
  KeyFileResult r;
  crypto_kdf_keygen(r.secret.data());
  char hex[2 * kFleetSecretBytes + 1];
  sodium_bin2hex(hex, sizeof hex, r.secret.data(), r.secret.size());
  const std::string text = std::string(hex) + "\n";
  sodium_memzero(hex, sizeof hex);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0)
    return Fail(KeyFileStatus::kUnwritable, path, std::string("cannot create the fleet key: ") + std::strerror(errno));
  const bool ok = ::fchmod(fd, 0600) == 0 &&  // the umask cannot widen it, but be explicit
                  ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) {
    ::unlink(path.c_str());
    return Fail(KeyFileStatus::kUnwritable, path, "cannot write the fleet key");
  }
  r.status = KeyFileStatus::kOk;
  return r;
}

}  // namespace pevsched
