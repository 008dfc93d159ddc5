#pragma once
// The authentication trailer every fleet message carries when security.auth is on
// (docs/security.md "Security"). The encoded LCM message is followed by
//
//   blob | run nonce (16) | seq (8) | utime (8) | sender (4) | epoch (4) | kind (4) | blob size (4) | "PVA2"
//
// with integers big-endian. The fixed 52-byte tail ends the datagram, so a receiver finds it
// from the end whatever the blob's size. Two kinds of blob:
//   - kMacs: one entry per receiver the sender addresses, receiver id (4) | tag (16), the tag a
//     keyed BLAKE2b-128 (crypto_generichash) under the key the sender shares with that receiver
//     alone, over len(channel) (4) | channel | payload | receiver (4) | tail. A station holds
//     only its own pairwise keys, so it can address others only as itself.
//   - kSigned: signature (64) | revoked count (4) | revoked station ids (4 each), the signature
//     Ed25519 (crypto_sign_detached) under the grid's key over the BLAKE2b-256 digest of
//     len(channel) | channel | payload | the blob after the signature | tail. Stations hold
//     only the grid's public key; the grid signs what only it may say (announcements, commits).
// A trailer rather than a header, so the bytes still start with the LCM fingerprint: lcm-spy
// and any LCM decoder read the message as before (they ignore bytes after it). The channel is
// inside every tag and signature, so a message cannot be moved to another channel.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pevsched {

inline constexpr size_t kRunNonceBytes = 16;
inline constexpr size_t kTagBytes = 16;
inline constexpr size_t kMacEntryBytes = 4 + kTagBytes;
inline constexpr size_t kSignatureBytes = 64;
inline constexpr size_t kTailBytes = kRunNonceBytes + 8 + 8 + 4 + 4 + 4 + 4 + 4;

using PairKey = std::array<uint8_t, 32>;
using SignPublicKey = std::array<uint8_t, 32>;
using SignSecretKey = std::array<uint8_t, 64>;
using RunNonce = std::array<uint8_t, kRunNonceBytes>;

// Calls sodium_init() once; false if libsodium cannot be used (then nothing here works).
bool SodiumReady();

struct TrailerFields {
  RunNonce nonce{};
  int64_t seq = 0;    // per sender, strictly increasing over all its messages in the run
  int64_t utime = 0;  // the sender's wall clock (µs since the epoch) when it sealed
  int32_t sender = 0;
  uint32_t epoch = 0;  // the key epoch the sender's key file was issued in
};

enum class SealKind : uint32_t { kMacs = 1, kSigned = 2 };

// payload | one tag per (receiver, the key shared with it) | tail.
std::vector<uint8_t> SealMacs(const std::string& channel, const void* payload, size_t size,
                              const TrailerFields& fields,
                              const std::vector<std::pair<int32_t, const PairKey*>>& receivers);
// payload | Ed25519 signature and the revocation list | tail.
std::vector<uint8_t> SealSigned(const std::string& channel, const void* payload, size_t size,
                                const TrailerFields& fields, const std::vector<int32_t>& revoked,
                                const SignSecretKey& key);

// A sealed message split into its payload and trailer, not yet verified.
struct SealedView {
  const uint8_t* payload = nullptr;
  size_t payload_size = 0;
  TrailerFields fields;
  SealKind kind = SealKind::kMacs;
  const uint8_t* blob = nullptr;  // between the payload and the tail
  size_t blob_size = 0;
};
// False if the bytes are too short for a trailer, lack its magic, or the blob's size does not
// fit its kind.
bool SplitSealed(const void* data, size_t size, SealedView* out);

enum class TagCheck { kValid, kInvalid, kNotAddressed };
// Whether the blob holds a tag for `receiver`, and it is right under `key` (constant time).
TagCheck CheckTag(const std::string& channel, const SealedView& view, int32_t receiver, const PairKey& key);
// True iff a kSigned view's signature is the holder of `key`'s.
bool SignatureValid(const std::string& channel, const SealedView& view, const SignPublicKey& key);
// The revocation list of a kSigned view (trust it only once SignatureValid).
std::vector<int32_t> SignedRevocations(const SealedView& view);

}  // namespace pevsched
