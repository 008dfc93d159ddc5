#include "transport/auth_envelope.hpp"

#include <cstring>

#include <sodium.h>

namespace pevsched {
namespace {

constexpr char kMagic[4] = {'P', 'V', 'A', '2'};
constexpr size_t kSignedHead = kSignatureBytes + 4;  // the signature and the revoked count
static_assert(sizeof(SignPublicKey) == crypto_sign_PUBLICKEYBYTES);
static_assert(sizeof(SignSecretKey) == crypto_sign_SECRETKEYBYTES);
static_assert(kSignatureBytes == crypto_sign_BYTES);
static_assert(kTagBytes >= crypto_generichash_BYTES_MIN);

void PutBig(uint8_t* p, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i, v >>= 8) p[i] = static_cast<uint8_t>(v);
}
uint64_t GetBig(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

void WriteTail(const TrailerFields& f, SealKind kind, size_t blob_size, uint8_t* p) {
  std::memcpy(p, f.nonce.data(), kRunNonceBytes);
  p += kRunNonceBytes;
  PutBig(p, static_cast<uint64_t>(f.seq), 8);
  PutBig(p + 8, static_cast<uint64_t>(f.utime), 8);
  PutBig(p + 16, static_cast<uint32_t>(f.sender), 4);
  PutBig(p + 20, f.epoch, 4);
  PutBig(p + 24, static_cast<uint32_t>(kind), 4);
  PutBig(p + 28, blob_size, 4);
  std::memcpy(p + 32, kMagic, 4);
}

// The channel, length-prefixed, then the payload: what every tag and signature starts with.
void HashChannelAndPayload(crypto_generichash_state* st, const std::string& channel, const uint8_t* payload,
                           size_t size) {
  uint8_t len[4];
  PutBig(len, static_cast<uint32_t>(channel.size()), 4);
  crypto_generichash_update(st, len, sizeof len);
  crypto_generichash_update(st, reinterpret_cast<const uint8_t*>(channel.data()), channel.size());
  crypto_generichash_update(st, payload, size);
}

// Keyed BLAKE2b-128 of one receiver's view: cheap enough to seal one per neighbour (about
// 0.5 µs each on the fleet's messages of a few hundred bytes, tools/bench/auth_bench).
void ComputeTag(const std::string& channel, const uint8_t* payload, size_t size, int32_t receiver,
                const uint8_t* tail, const PairKey& key, uint8_t* tag) {
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.data(), key.size(), kTagBytes);
  HashChannelAndPayload(&st, channel, payload, size);
  uint8_t who[4];
  PutBig(who, static_cast<uint32_t>(receiver), 4);
  crypto_generichash_update(&st, who, sizeof who);
  crypto_generichash_update(&st, tail, kTailBytes);
  crypto_generichash_final(&st, tag, kTagBytes);
}

// What the grid signs: a digest of everything but the signature itself.
void SignedDigest(const std::string& channel, const uint8_t* payload, size_t size, const uint8_t* rest,
                  size_t rest_size, const uint8_t* tail, uint8_t digest[32]) {
  crypto_generichash_state st;
  crypto_generichash_init(&st, nullptr, 0, 32);
  HashChannelAndPayload(&st, channel, payload, size);
  crypto_generichash_update(&st, rest, rest_size);
  crypto_generichash_update(&st, tail, kTailBytes);
  crypto_generichash_final(&st, digest, 32);
}

// payload | blob (blob_size bytes, left for the caller) | tail.
std::vector<uint8_t> Frame(const void* payload, size_t size, const TrailerFields& f, SealKind kind, size_t blob_size) {
  std::vector<uint8_t> out(size + blob_size + kTailBytes);
  if (size > 0) std::memcpy(out.data(), payload, size);
  WriteTail(f, kind, blob_size, out.data() + size + blob_size);
  return out;
}

}  // namespace

bool SodiumReady() {
  static const bool ready = sodium_init() >= 0;
  return ready;
}

std::vector<uint8_t> SealMacs(const std::string& channel, const void* payload, size_t size,
                              const TrailerFields& fields,
                              const std::vector<std::pair<int32_t, const PairKey*>>& receivers) {
  std::vector<uint8_t> out = Frame(payload, size, fields, SealKind::kMacs, receivers.size() * kMacEntryBytes);
  const uint8_t* tail = out.data() + out.size() - kTailBytes;
  uint8_t* entry = out.data() + size;
  for (const auto& [receiver, key] : receivers) {
    PutBig(entry, static_cast<uint32_t>(receiver), 4);
    ComputeTag(channel, out.data(), size, receiver, tail, *key, entry + 4);
    entry += kMacEntryBytes;
  }
  return out;
}

std::vector<uint8_t> SealSigned(const std::string& channel, const void* payload, size_t size,
                                const TrailerFields& fields, const std::vector<int32_t>& revoked,
                                const SignSecretKey& key) {
  const size_t blob = kSignedHead + 4 * revoked.size();
  std::vector<uint8_t> out = Frame(payload, size, fields, SealKind::kSigned, blob);
  uint8_t* sig = out.data() + size;
  PutBig(sig + kSignatureBytes, revoked.size(), 4);
  for (size_t i = 0; i < revoked.size(); ++i) PutBig(sig + kSignedHead + 4 * i, static_cast<uint32_t>(revoked[i]), 4);
  uint8_t digest[32];
  SignedDigest(channel, out.data(), size, sig + kSignatureBytes, blob - kSignatureBytes, sig + blob, digest);
  crypto_sign_detached(sig, nullptr, digest, sizeof digest, key.data());
  return out;
}

bool SplitSealed(const void* data, size_t size, SealedView* out) {
  if (data == nullptr || size < kTailBytes) return false;
  const auto* bytes = static_cast<const uint8_t*>(data);
  const uint8_t* t = bytes + size - kTailBytes;
  const uint8_t* after_nonce = t + kRunNonceBytes;
  if (std::memcmp(after_nonce + 32, kMagic, 4) != 0) return false;
  const uint64_t kind = GetBig(after_nonce + 24, 4), blob = GetBig(after_nonce + 28, 4);
  if (blob > size - kTailBytes) return false;
  if (kind == static_cast<uint64_t>(SealKind::kMacs)) {
    if (blob % kMacEntryBytes != 0) return false;
  } else if (kind == static_cast<uint64_t>(SealKind::kSigned)) {
    if (blob < kSignedHead || GetBig(t - blob + kSignatureBytes, 4) != (blob - kSignedHead) / 4 ||
        (blob - kSignedHead) % 4 != 0)
      return false;
  } else {
    return false;
  }
  out->payload = bytes;
  out->payload_size = size - kTailBytes - blob;
  out->blob = bytes + out->payload_size;
  out->blob_size = blob;
  out->kind = static_cast<SealKind>(kind);
  std::memcpy(out->fields.nonce.data(), t, kRunNonceBytes);
  out->fields.seq = static_cast<int64_t>(GetBig(after_nonce, 8));
  out->fields.utime = static_cast<int64_t>(GetBig(after_nonce + 8, 8));
  out->fields.sender = static_cast<int32_t>(static_cast<uint32_t>(GetBig(after_nonce + 16, 4)));
  out->fields.epoch = static_cast<uint32_t>(GetBig(after_nonce + 20, 4));
  return true;
}

TagCheck CheckTag(const std::string& channel, const SealedView& v, int32_t receiver, const PairKey& key) {
  if (v.kind != SealKind::kMacs) return TagCheck::kInvalid;
  const uint8_t* tail = v.blob + v.blob_size;
  for (size_t at = 0; at < v.blob_size; at += kMacEntryBytes) {
    if (static_cast<int32_t>(static_cast<uint32_t>(GetBig(v.blob + at, 4))) != receiver) continue;
    uint8_t expected[kTagBytes];
    ComputeTag(channel, v.payload, v.payload_size, receiver, tail, key, expected);
    return sodium_memcmp(expected, v.blob + at + 4, kTagBytes) == 0 ? TagCheck::kValid : TagCheck::kInvalid;
  }
  return TagCheck::kNotAddressed;
}

bool SignatureValid(const std::string& channel, const SealedView& v, const SignPublicKey& key) {
  if (v.kind != SealKind::kSigned) return false;
  uint8_t digest[32];
  SignedDigest(channel, v.payload, v.payload_size, v.blob + kSignatureBytes, v.blob_size - kSignatureBytes,
               v.blob + v.blob_size, digest);
  return crypto_sign_verify_detached(v.blob, digest, sizeof digest, key.data()) == 0;
}

std::vector<int32_t> SignedRevocations(const SealedView& v) {
  std::vector<int32_t> ids;
  if (v.kind != SealKind::kSigned) return ids;
  for (size_t at = kSignedHead; at + 4 <= v.blob_size; at += 4)
    ids.push_back(static_cast<int32_t>(static_cast<uint32_t>(GetBig(v.blob + at, 4))));
  return ids;
}

}  // namespace pevsched
