#pragma once
// Typed helpers over the Bus for lcm-gen types: decoding never throws, publishing refuses a
// message whose arrays disagree with their length fields.
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "transport/auth_envelope.hpp"
#include "transport/bus.hpp"
#include "protocol/message_checks.hpp"
#include "protocol/message_layout.hpp"

namespace pevsched {

// Larger than any message the fleet sends; a bigger buffer is treated as garbage.
inline constexpr size_t kMaxMessageBytes = size_t{1} << 28;

// The 8-byte big-endian type fingerprint every LCM message starts with.
inline bool ReadFingerprint(const void* data, size_t size, int64_t* out) {
  if (data == nullptr || size < 8) return false;
  const auto* p = static_cast<const uint8_t*>(data);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  *out = static_cast<int64_t>(v);
  return true;
}

namespace detail {
template <class T>
bool DecodeExact(const void* data, size_t size, T* out) {
  int64_t fingerprint = 0;
  if (!ReadFingerprint(data, size, &fingerprint) || size > kMaxMessageBytes ||
      fingerprint != T::getHash() || !LayoutPlausible(T::getTypeName(), data, size))
    return false;
  try {
    return out->decode(data, 0, static_cast<int>(size)) == static_cast<int>(size);
  } catch (const std::exception&) {
    return false;
  }
}
}  // namespace detail

// False (never an exception) for another type, short, long or corrupt bytes; *out is then
// unspecified. The fingerprint and the length fields are checked first (LayoutPlausible), so
// bad bytes cost no allocation beyond the size of the buffer. A message sealed with an auth
// trailer (auth_envelope.hpp) decodes to its payload: this does not verify the MAC, which is
// AuthBus's job before any fleet handler sees a byte; offline tools reading a log decode the
// sealed messages they recorded.
template <class T>
bool Decode(const void* data, size_t size, T* out) {
  if (detail::DecodeExact(data, size, out)) return true;
  SealedView sealed;
  return SplitSealed(data, size, &sealed) && detail::DecodeExact(sealed.payload, sealed.payload_size, out);
}

template <class T>
bool Decode(const ReceivedMessage& msg, T* out) {
  return Decode(msg.data, msg.size, out);
}

// The encoded bytes (fingerprint included); empty if the message cannot be encoded.
template <class T>
std::vector<uint8_t> Encode(const T& msg) {
  std::vector<uint8_t> buf;
  if (!ShapeOk(msg)) return buf;
  const int size = msg.getEncodedSize();
  if (size <= 0) return buf;
  buf.resize(static_cast<size_t>(size));
  if (msg.encode(buf.data(), 0, size) != size) buf.clear();
  return buf;
}

template <class T>
bool PublishMessage(Bus& bus, const std::string& channel, const T& msg) {
  const std::vector<uint8_t> buf = Encode(msg);
  return !buf.empty() && bus.Publish(channel, buf.data(), buf.size());
}

// Decode, then the header, then finiteness, then ranges, enums and text: kNone means *out may
// be used.
template <class T>
DropReason Screen(const ReceivedMessage& msg, const HeaderFilter& filter, T* out) {
  if (!Decode(msg, out)) return DropReason::kUndecodable;
  if (const DropReason r = CheckHeader(out->header, filter); r != DropReason::kNone) return r;
  if (!AllFinite(*out)) return DropReason::kNonFinite;
  if (!ValuesOk(*out)) return DropReason::kOutOfRange;
  return DropReason::kNone;
}

}  // namespace pevsched
