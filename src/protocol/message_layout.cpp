#include "protocol/message_layout.hpp"

#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace pevsched {
namespace {

const char* const kLayoutDump =
#include "pev/lcm_layout.inc"
    ;

struct Struct;

struct Field {
  std::string type;  // primitive name, "string", or a struct's short name
  std::string name;
  struct Dim {
    int64_t value = 0;   // (const) dimension
    int var_field = -1;  // (var) dimension: index of an earlier integer field
  };
  std::vector<Dim> dims;
  // Resolved once the whole table is parsed.
  int primitive_bytes = 0;  // 0: string or struct
  bool integer = false;
  const Struct* nested = nullptr;
};

struct Struct {
  std::vector<Field> fields;
};
using Layouts = std::map<std::string, Struct, std::less<>>;

std::string ShortName(const std::string& name) {
  const auto dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(dot + 1);
}

int PrimitiveBytes(const std::string& type) {
  static const std::map<std::string, int> sizes = {
      {"int8_t", 1}, {"int16_t", 2}, {"int32_t", 4}, {"int64_t", 8}, {"float", 4},
      {"double", 8}, {"boolean", 1}, {"byte", 1}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

bool ParseDims(std::istringstream& in, const Struct& s, Field* f) {
  std::string open, kind, dim, close;
  while (in >> open >> kind >> dim >> close) {
    if (open != "[" || close != "]") return false;
    Field::Dim d;
    if (kind == "(const)") {
      d.value = std::stoll(dim);
    } else if (kind == "(var)") {
      for (size_t i = 0; i < s.fields.size(); ++i)
        if (s.fields[i].name == dim) d.var_field = static_cast<int>(i);
      if (d.var_field < 0) return false;
    } else {
      return false;
    }
    f->dims.push_back(d);
  }
  return true;
}

// lcm-gen -d prints "struct pkg.name [hash=...]" then one tab-indented line per field:
// "<type> <name> [ (var) n ] [ (const) 3 ]...".
bool Parse(const char* dump, Layouts* out) {
  std::istringstream lines(dump);
  std::string line;
  Struct* current = nullptr;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    std::string first, second;
    if (!(in >> first >> second)) continue;
    if (line.rfind("struct ", 0) == 0) {
      current = &(*out)[ShortName(second)];
      continue;
    }
    if (current == nullptr || line[0] != '\t') return false;
    Field f;
    f.type = ShortName(first);
    f.name = second;
    if (!ParseDims(in, *current, &f)) return false;
    current->fields.push_back(f);
  }
  for (auto& [name, s] : *out) {
    for (Field& f : s.fields) {
      f.primitive_bytes = PrimitiveBytes(f.type);
      f.integer = f.type.rfind("int", 0) == 0;
      if (f.primitive_bytes == 0 && f.type != "string") {
        const auto it = out->find(f.type);
        if (it == out->end()) return false;
        f.nested = &it->second;
      }
    }
  }
  return !out->empty();
}

struct Table {
  Layouts layouts;
  bool ok = false;
};
const Table& GetTable() {
  static const Table table = [] {
    Table t;
    t.ok = Parse(kLayoutDump, &t.layouts);
    return t;
  }();
  return table;
}

class Walker {
 public:
  Walker(const uint8_t* data, size_t size) : p_(data), size_(size) {}

  bool Walk(const Struct& s) {
    if (++depth_ > 32) return false;
    std::vector<int64_t> scalars(s.fields.size(), 0);  // integer fields: the possible dims
    for (size_t i = 0; i < s.fields.size(); ++i) {
      const Field& f = s.fields[i];
      int64_t count = 1;
      for (const Field::Dim& d : f.dims) {
        const int64_t n = d.var_field >= 0 ? scalars[static_cast<size_t>(d.var_field)] : d.value;
        // Every leading product is bounded too: lcm-gen resizes the outer vectors first.
        if (n < 0 || (n > 0 && count > MaxCount() / n)) return false;
        count *= n;
      }
      if (!Elements(f, count, f.dims.empty() && f.integer ? &scalars[i] : nullptr)) return false;
    }
    --depth_;
    return true;
  }
  size_t pos() const { return pos_; }
  void Skip(size_t n) { pos_ += n; }

 private:
  // No element takes less than a byte (bar empty structs); slack for valid empty arrays.
  int64_t MaxCount() const { return static_cast<int64_t>(size_) + 1024; }
  size_t Left() const { return size_ - pos_; }

  int64_t ReadSigned(int bytes) const {
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | p_[pos_ + static_cast<size_t>(i)];
    const int shift = 64 - 8 * bytes;
    return static_cast<int64_t>(v << shift) >> shift;  // sign-extend
  }

  bool Elements(const Field& f, int64_t count, int64_t* scalar) {
    if (f.primitive_bytes > 0) {
      const auto total = static_cast<uint64_t>(count) * static_cast<uint64_t>(f.primitive_bytes);
      if (total > Left()) return false;
      if (scalar != nullptr) *scalar = ReadSigned(f.primitive_bytes);
      pos_ += total;
      return true;
    }
    for (int64_t i = 0; i < count; ++i) {
      if (f.nested != nullptr) {
        if (!Walk(*f.nested)) return false;
        continue;
      }
      if (Left() < 4) return false;
      const int64_t len = ReadSigned(4);  // a string's length includes its NUL
      pos_ += 4;
      if (len < 1 || static_cast<uint64_t>(len) > Left()) return false;
      // NUL-terminated with no NUL inside: lcm-gen's encoders write strlen() + 1 bytes, so a
      // string with an embedded NUL decodes to one that cannot be re-encoded to its own
      // getEncodedSize() (found by fuzz_decode_gradient_t), and other languages' decoders read
      // it differently.
      const auto* str = p_ + pos_;
      if (str[len - 1] != 0 || std::memchr(str, 0, static_cast<size_t>(len - 1)) != nullptr) return false;
      pos_ += static_cast<size_t>(len);
    }
    return true;
  }

  const uint8_t* p_;
  size_t size_;
  size_t pos_ = 0;
  int depth_ = 0;
};

}  // namespace

bool LayoutTableOk() { return GetTable().ok; }

bool LayoutPlausible(std::string_view type_name, const void* data, size_t size) {
  const Layouts& layouts = GetTable().layouts;
  const auto it = layouts.find(type_name);
  if (it == layouts.end()) return true;
  if (data == nullptr || size < 8) return false;
  Walker w(static_cast<const uint8_t*>(data), size);
  w.Skip(8);  // fingerprint; nested structs carry none
  return w.Walk(it->second) && w.pos() == size;
}

}  // namespace pevsched
