// The generic decoder of LcmTypes: LCM's wire format (big-endian, a fingerprint only at the
// top, a string as int32 length with its NUL, arrays row-major) read against a parsed type.
#include <cstring>

#include "spy/lcm_types.hpp"
#include "transport/auth_envelope.hpp"
#include "protocol/codec.hpp"

namespace pevsched {
namespace {

int PrimitiveBytes(const std::string& type) {
  if (type == "int8_t" || type == "byte" || type == "boolean") return 1;
  if (type == "int16_t") return 2;
  if (type == "int32_t" || type == "float") return 4;
  if (type == "int64_t" || type == "double") return 8;
  return 0;  // string or struct
}

class Reader {
 public:
  Reader(const LcmTypes& types, const uint8_t* p, size_t size) : types_(types), p_(p), size_(size) {}

  // out may be null: the bytes are only walked.
  bool Struct(const LcmStruct& s, nlohmann::json* out) {
    if (++depth_ > 32) return false;  // a type that nests itself through arrays
    std::vector<int64_t> scalars(s.members.size(), 0);
    if (out != nullptr) *out = nlohmann::json::object();
    for (size_t i = 0; i < s.members.size(); ++i) {
      const LcmMember& m = s.members[i];
      nlohmann::json value;
      if (!Array(m, 0, scalars, out != nullptr ? &value : nullptr, m.dims.empty() ? &scalars[i] : nullptr)) return false;
      if (out != nullptr) (*out)[m.name] = std::move(value);
    }
    --depth_;
    return true;
  }
  size_t pos() const { return pos_; }

 private:
  size_t Left() const { return size_ - pos_; }
  uint64_t Raw(int bytes) {
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | p_[pos_++];
    return v;
  }
  int64_t Signed(int bytes) {
    const int shift = 64 - 8 * bytes;
    return static_cast<int64_t>(Raw(bytes) << shift) >> shift;
  }

  bool Array(const LcmMember& m, size_t dim, const std::vector<int64_t>& scalars, nlohmann::json* out, int64_t* scalar) {
    if (dim == m.dims.size()) return Element(m, out, scalar);
    const LcmMember::Dim& d = m.dims[dim];
    const int64_t n = d.variable ? scalars[static_cast<size_t>(d.member)] : d.value;
    // Every element takes at least a byte (bar empty structs): a count the bytes cannot back
    // is corrupt, and is refused before anything is allocated for it.
    if (n < 0 || n > static_cast<int64_t>(Left()) + 1024) return false;
    if (out != nullptr) *out = nlohmann::json::array();
    for (int64_t i = 0; i < n; ++i) {
      nlohmann::json element;
      if (!Array(m, dim + 1, scalars, out != nullptr ? &element : nullptr, nullptr)) return false;
      if (out != nullptr) out->push_back(std::move(element));
    }
    return true;
  }

  bool Element(const LcmMember& m, nlohmann::json* out, int64_t* scalar) {
    const int bytes = PrimitiveBytes(m.type);
    if (bytes > 0) {
      if (Left() < static_cast<size_t>(bytes)) return false;
      nlohmann::json v;
      if (m.type == "double") {
        const uint64_t raw = Raw(8);
        double d;
        std::memcpy(&d, &raw, 8);
        v = d;
      } else if (m.type == "float") {
        const auto raw = static_cast<uint32_t>(Raw(4));
        float f;
        std::memcpy(&f, &raw, 4);
        v = f;
      } else if (m.type == "byte") {
        v = Raw(1);
      } else if (m.type == "boolean") {
        v = Raw(1) != 0;
      } else {
        const int64_t x = Signed(bytes);
        if (scalar != nullptr) *scalar = x;
        v = x;
      }
      if (out != nullptr) *out = std::move(v);
      return true;
    }
    if (m.type == "string") {
      if (Left() < 4) return false;
      const int64_t len = Signed(4);  // includes the NUL
      if (len < 1 || static_cast<uint64_t>(len) > Left()) return false;
      const auto* str = reinterpret_cast<const char*>(p_ + pos_);
      // NUL-terminated with no NUL inside, as every LCM encoder writes it.
      if (str[len - 1] != 0 || std::memchr(str, 0, static_cast<size_t>(len - 1)) != nullptr) return false;
      if (out != nullptr) *out = std::string(str, static_cast<size_t>(len - 1));
      pos_ += static_cast<size_t>(len);
      return true;
    }
    return Struct(*types_.Find(m.type), out);  // Resolve() checked every member's type
  }

  const LcmTypes& types_;
  const uint8_t* p_;
  size_t size_;
  size_t pos_ = 0;
  int depth_ = 0;
};

bool DecodeExact(const LcmTypes& types, const uint8_t* data, size_t size, nlohmann::json* out, const LcmStruct** type) {
  int64_t fingerprint = 0;
  if (!ReadFingerprint(data, size, &fingerprint) || size > kMaxMessageBytes) return false;
  const LcmStruct* s = types.FindByFingerprint(fingerprint);
  if (s == nullptr) return false;
  Reader r(types, data + 8, size - 8);
  if (!r.Struct(*s, out) || r.pos() != size - 8) return false;
  if (type != nullptr) *type = s;
  return true;
}

}  // namespace

bool LcmTypes::Decode(const void* data, size_t size, nlohmann::json* out, const LcmStruct** type) const {
  // Sealed first when the trailer's magic is there (most of a fleet log): one walk per message.
  SealedView sealed;
  if (SplitSealed(data, size, &sealed) && DecodeExact(*this, sealed.payload, sealed.payload_size, out, type))
    return true;
  return DecodeExact(*this, static_cast<const uint8_t*>(data), size, out, type);
}

}  // namespace pevsched
