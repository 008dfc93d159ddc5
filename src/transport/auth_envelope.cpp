#include "transport/auth_envelope.hpp"

#include <cstring>

#include <sodium.h>

namespace pevsched {
namespace {

constexpr char kMagic[4] = {'P', 'V', 'A', '1'};
constexpr char kKdfContext[crypto_kdf_CONTEXTBYTES + 1] = "pevfleet";
static_assert(sizeof(SenderKey) >= crypto_generichash_KEYBYTES_MIN && sizeof(SenderKey) <= crypto_generichash_KEYBYTES_MAX);
static_assert(kMacBytes >= crypto_generichash_BYTES_MIN && kMacBytes <= crypto_generichash_BYTES_MAX);
static_assert(kFleetSecretBytes == crypto_kdf_KEYBYTES);

void PutBig(uint8_t* p, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i, v >>= 8) p[i] = static_cast<uint8_t>(v);
}
uint64_t GetBig(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

// The trailer's fields, everything before the MAC.
void WriteFields(const TrailerFields& f, uint8_t* p) {
  std::memcpy(p, f.nonce.data(), kRunNonceBytes);
  p += kRunNonceBytes;
  PutBig(p, static_cast<uint64_t>(f.seq), 8);
  PutBig(p + 8, static_cast<uint64_t>(f.utime), 8);
  PutBig(p + 16, static_cast<uint32_t>(f.sender), 4);
  std::memcpy(p + 20, kMagic, 4);
}

// Keyed BLAKE2b-256 (libsodium's crypto_generichash): a MAC, and about twice as fast as
// HMAC-SHA-512-256 on the fleet's messages of a few hundred bytes (tools/bench/auth_bench).
void ComputeMac(const std::string& channel, const uint8_t* payload, size_t size,
                const uint8_t* fields, const SenderKey& key, uint8_t* mac) {
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.data(), key.size(), kMacBytes);
  uint8_t len[4];
  PutBig(len, static_cast<uint32_t>(channel.size()), 4);
  crypto_generichash_update(&st, len, sizeof len);
  crypto_generichash_update(&st, reinterpret_cast<const uint8_t*>(channel.data()), channel.size());
  crypto_generichash_update(&st, payload, size);
  crypto_generichash_update(&st, fields, kTrailerBytes - kMacBytes);
  crypto_generichash_final(&st, mac, kMacBytes);
}

}  // namespace

bool SodiumReady() {
  static const bool ready = sodium_init() >= 0;
  return ready;
}

const SenderKey& SenderKeys::For(int32_t sender) {
  const int64_t slot = int64_t{sender} - kFirstCached;
  SenderKey* key = &scratch_;
  if (slot >= 0 && slot < kCached) {
    const auto i = static_cast<size_t>(slot);
    if (keys_.size() <= i) {
      keys_.resize(i + 1);
      derived_.resize(i + 1, false);
    }
    if (derived_[i]) return keys_[i];
    derived_[i] = true;
    key = &keys_[i];
  }
  crypto_kdf_derive_from_key(key->data(), key->size(), static_cast<uint32_t>(sender), kKdfContext, secret_.data());
  return *key;
}

std::vector<uint8_t> Seal(const std::string& channel, const void* payload, size_t size,
                          const TrailerFields& fields, const SenderKey& key) {
  std::vector<uint8_t> out(size + kTrailerBytes);
  if (size > 0) std::memcpy(out.data(), payload, size);
  uint8_t* trailer = out.data() + size;
  WriteFields(fields, trailer);
  ComputeMac(channel, out.data(), size, trailer, key, trailer + kTrailerBytes - kMacBytes);
  return out;
}

bool SplitSealed(const void* data, size_t size, SealedView* out) {
  if (data == nullptr || size < kTrailerBytes) return false;
  const auto* bytes = static_cast<const uint8_t*>(data);
  const uint8_t* t = bytes + size - kTrailerBytes;
  const uint8_t* after_nonce = t + kRunNonceBytes;
  if (std::memcmp(after_nonce + 20, kMagic, 4) != 0) return false;
  out->payload = bytes;
  out->payload_size = size - kTrailerBytes;
  std::memcpy(out->fields.nonce.data(), t, kRunNonceBytes);
  out->fields.seq = static_cast<int64_t>(GetBig(after_nonce, 8));
  out->fields.utime = static_cast<int64_t>(GetBig(after_nonce + 8, 8));
  out->fields.sender = static_cast<int32_t>(static_cast<uint32_t>(GetBig(after_nonce + 16, 4)));
  out->mac = t + kTrailerBytes - kMacBytes;
  return true;
}

bool MacValid(const std::string& channel, const SealedView& view, const SenderKey& key) {
  uint8_t expected[kMacBytes];
  const uint8_t* fields = view.payload + view.payload_size;
  ComputeMac(channel, view.payload, view.payload_size, fields, key, expected);
  return sodium_memcmp(expected, view.mac, kMacBytes) == 0;
}

}  // namespace pevsched
