// The LCM type language as lcm-gen reads it (lcmgen/lcmgen.c, tokenize.c), and its hash.
#include "spy/lcm_types.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <fmt/format.h>

namespace pevsched {
namespace {

const std::set<std::string, std::less<>> kPrimitives = {
    "int8_t", "int16_t", "int32_t", "int64_t", "byte", "float", "double", "string", "boolean"};
const std::set<std::string, std::less<>> kDimensionTypes = {"int8_t", "int16_t", "int32_t", "int64_t"};

// lcmgen.c's hash_update and hash_string_update, on int64 as there: `c` is a (signed) char, the
// shift right is arithmetic, and the sum wraps (done in uint64 to keep it defined).
int64_t HashUpdate(int64_t v, char c) {
  const auto u = static_cast<uint64_t>(v);
  const auto mixed = (u << 8) ^ static_cast<uint64_t>(v >> 55);
  return static_cast<int64_t>(mixed + static_cast<uint64_t>(static_cast<int64_t>(c)));
}
int64_t HashString(int64_t v, std::string_view s) {
  v = HashUpdate(v, static_cast<char>(s.size()));
  for (const char c : s) v = HashUpdate(v, c);
  return v;
}

// lcmgen.c's lcm_struct_hash: the struct's own name is left out on purpose (renaming a type
// keeps its fingerprint); a member's type name only for primitives.
int64_t BaseHash(const LcmStruct& s) {
  int64_t v = 0x12345678;
  for (const LcmMember& m : s.members) {
    v = HashString(v, m.name);
    if (kPrimitives.count(m.type) != 0) v = HashString(v, m.type);
    v = HashUpdate(v, static_cast<char>(m.dims.size()));
    for (const LcmMember::Dim& d : m.dims) {
      v = HashUpdate(v, static_cast<char>(d.variable ? 1 : 0));  // LCM_CONST = 0, LCM_VAR = 1
      v = HashString(v, d.size);
    }
  }
  return v;
}

bool IsIdentifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

struct Token {
  std::string text;  // empty at the end of the file
  int line = 0;
};

// Words (identifiers, dotted names, numbers) and one-character punctuation; // and /* */
// comments are skipped.
class Tokenizer {
 public:
  Tokenizer(std::string path, std::string_view text) : path_(std::move(path)), text_(text) {}

  bool Next(Token* t, std::string* error) {
    for (;;) {
      while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) Advance();
      if (text_.compare(pos_, 2, "//") == 0) {
        while (pos_ < text_.size() && text_[pos_] != '\n') Advance();
      } else if (text_.compare(pos_, 2, "/*") == 0) {
        const int start = line_;
        const size_t end = text_.find("*/", pos_ + 2);
        if (end == std::string_view::npos) return Fail(start, "a comment closed by '*/'", "the end of the file", error);
        while (pos_ < end + 2) Advance();
      } else {
        break;
      }
    }
    t->line = line_;
    t->text.clear();
    if (pos_ >= text_.size()) return true;
    const char c = text_[pos_];
    if (std::string_view("{}[];,=").find(c) != std::string_view::npos) {
      t->text = std::string(1, c);
      Advance();
      return true;
    }
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                   std::string_view("_.+-").find(text_[pos_]) != std::string_view::npos)) {
      t->text += text_[pos_];
      Advance();
    }
    if (t->text.empty()) return Fail(line_, "a name, a number or one of { } [ ] ; , =", std::string(1, c), error);
    return true;
  }

  bool Fail(int line, std::string_view expected, std::string_view got, std::string* error) const {
    *error = fmt::format("{}:{}: expected {}, got '{}'", path_, line, expected, got);
    return false;
  }
  const std::string& path() const { return path_; }

 private:
  void Advance() { line_ += text_[pos_++] == '\n' ? 1 : 0; }
  std::string path_;
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
};

class Parser {
 public:
  Parser(const std::string& path, std::string_view text, std::string* error) : tok_(path, text), error_(error) {}

  bool File(std::vector<LcmStruct>* out) {
    if (!Advance()) return false;
    if (t_.text == "package") {
      if (!Advance() || !Name("a package name", true)) return false;
      package_ = t_.text;
      if (!Advance() || !Expect(";")) return false;
    }
    while (!t_.text.empty()) {
      if (t_.text != "struct") return Fail("'struct' (enums are not read)");
      LcmStruct s;
      constants_.clear();
      s.file = tok_.path();
      s.line = t_.line;
      if (!Advance() || !Name("a struct name", false)) return false;
      s.full_name = package_.empty() ? t_.text : package_ + "." + t_.text;
      if (!Advance() || !Expect("{")) return false;
      while (t_.text != "}") {
        if (t_.text.empty()) return Fail("a member or '}'");
        if (!Member(&s)) return false;
      }
      if (!Advance()) return false;
      if (t_.text == ";" && !Advance()) return false;
      out->push_back(std::move(s));
    }
    return true;
  }

 private:
  bool Advance() { return tok_.Next(&t_, error_); }
  bool Fail(std::string_view expected) {
    return tok_.Fail(t_.line, expected, t_.text.empty() ? "the end of the file" : t_.text, error_);
  }
  bool Expect(std::string_view what) {
    if (t_.text != what) return Fail(fmt::format("'{}'", what));
    return Advance();
  }
  bool Name(std::string_view what, bool dotted) {
    bool ok = !t_.text.empty();
    size_t from = 0;
    while (ok) {
      const size_t dot = dotted ? t_.text.find('.', from) : std::string::npos;
      ok = IsIdentifier(std::string_view(t_.text).substr(from, dot == std::string::npos ? std::string::npos : dot - from));
      if (dot == std::string::npos) break;
      from = dot + 1;
    }
    return ok || Fail(what);
  }
  const LcmMember* FindMember(const LcmStruct& s, const std::string& name) const {
    for (const LcmMember& m : s.members)
      if (m.name == name) return &m;
    return nullptr;
  }

  // const TYPE NAME = VALUE [, NAME = VALUE]... ;  (kept only to size arrays)
  bool Constants(LcmStruct* s) {
    if (!Advance()) return false;
    if (kPrimitives.count(t_.text) == 0 || t_.text == "string" || t_.text == "byte")
      return Fail("a constant's type (int8_t, int16_t, int32_t, int64_t, float, double, boolean)");
    const std::string type = t_.text;
    do {
      if (!Advance() || !Name("a constant's name", false)) return false;
      const std::string name = t_.text;
      if (FindMember(*s, name) != nullptr || constants_.count(name) != 0) return Fail("a name not already used");
      if (!Advance() || !Expect("=")) return false;
      if (t_.text.empty() || t_.text.size() > 64 || !std::isalnum(static_cast<unsigned char>(t_.text.back()))) return Fail("a constant's value");
      constants_[name] = {type, t_.text};
      if (!Advance()) return false;
    } while (t_.text == ",");
    return Expect(";");
  }

  bool Dimension(const LcmStruct& s, LcmMember* m) {
    LcmMember::Dim d;
    if (std::isdigit(static_cast<unsigned char>(t_.text.empty() ? 'x' : t_.text[0]))) {
      size_t used = 0;
      try {
        d.value = std::stoll(t_.text, &used, 0);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != t_.text.size() || d.value <= 0) return Fail("a constant array size > 0");
      d.size = t_.text;
    } else if (const auto c = constants_.find(t_.text); c != constants_.end()) {
      size_t used = 0;
      try {
        d.value = std::stoll(c->second.value, &used, 0);
      } catch (const std::exception&) {
        used = 0;
      }
      if (kDimensionTypes.count(c->second.type) == 0 || used != c->second.value.size() || d.value <= 0)
        return Fail("an integer constant > 0 as array size");
      d.size = c->second.value;  // lcm-gen hashes a constant size by its value
    } else {
      const LcmMember* by = FindMember(s, t_.text);
      if (by == nullptr || !by->dims.empty() || kDimensionTypes.count(by->type) == 0)
        return Fail("an array size: a number, an integer constant, or an earlier integer member");
      d.variable = true;
      d.size = t_.text;
      d.member = static_cast<int>(by - s.members.data());
    }
    m->dims.push_back(d);
    if (!Advance()) return false;
    return Expect("]");
  }

  // TYPE NAME [DIM]... [, NAME [DIM]...]... ;
  bool Member(LcmStruct* s) {
    if (t_.text == "const") return Constants(s);
    if (!Name("a member's type", true)) return false;
    std::string type = t_.text;
    if (kPrimitives.count(type) == 0 && type.find('.') == std::string::npos && !package_.empty())
      type = package_ + "." + type;
    do {
      if (!Advance() || !Name("a member's name", false)) return false;
      if (FindMember(*s, t_.text) != nullptr || constants_.count(t_.text) != 0) return Fail("a member name not already used");
      LcmMember m;
      m.type = type;
      m.name = t_.text;
      m.line = t_.line;
      if (!Advance()) return false;
      while (t_.text == "[") {
        if (!Advance() || !Dimension(*s, &m)) return false;
      }
      s->members.push_back(std::move(m));
    } while (t_.text == ",");
    return Expect(";");
  }

  struct Constant {
    std::string type, value;
  };
  Tokenizer tok_;
  std::string* error_;
  Token t_;
  std::string package_;
  std::map<std::string, Constant> constants_;  // the struct's so far (lcm-gen sizes arrays by them)
};

// What lcm-gen's generated getHash() computes: the base hash plus, for every non-primitive
// member, its type's hash (0 for a type already on the path: recursion ends), rotated left by
// one bit.
uint64_t RecursiveHash(const LcmStruct& s, const std::map<std::string, LcmStruct, std::less<>>& all,
                       std::vector<const LcmStruct*>* path) {
  if (std::find(path->begin(), path->end(), &s) != path->end()) return 0;
  path->push_back(&s);
  auto hash = static_cast<uint64_t>(s.base_hash);
  for (const LcmMember& m : s.members)
    if (kPrimitives.count(m.type) == 0) hash += RecursiveHash(all.find(m.type)->second, all, path);
  path->pop_back();
  return (hash << 1) + ((hash >> 63) & 1);
}

}  // namespace

bool LcmTypes::AddFile(const std::string& path, std::string_view text, std::string* error) {
  std::vector<LcmStruct> parsed;
  if (!Parser(path, text, error).File(&parsed)) return false;
  for (LcmStruct& s : parsed) {
    if (const LcmStruct* old = Find(s.full_name)) {
      *error = fmt::format("{}:{}: expected a new type, got '{}' (already in {}:{})", path, s.line, s.full_name,
                           old->file, old->line);
      return false;
    }
    std::string name = s.full_name;
    structs_.emplace(std::move(name), std::move(s));
  }
  return true;
}

bool LcmTypes::Resolve(std::string* error) {
  for (auto& [name, s] : structs_) {
    for (const LcmMember& m : s.members)
      if (kPrimitives.count(m.type) == 0 && Find(m.type) == nullptr) {
        *error = fmt::format("{}:{}: expected a known type for member '{}', got '{}'", s.file, m.line, m.name, m.type);
        return false;
      }
    s.base_hash = BaseHash(s);
  }
  by_fingerprint_.clear();
  for (auto& [name, s] : structs_) {
    std::vector<const LcmStruct*> path;
    s.fingerprint = static_cast<int64_t>(RecursiveHash(s, structs_, &path));
    by_fingerprint_.emplace(s.fingerprint, &s);
  }
  return true;
}

bool LcmTypes::LoadDirectory(const std::string& dir, std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    *error = fmt::format("{}: expected a directory of .lcm files", dir);
    return false;
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".lcm") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    *error = fmt::format("{}: expected .lcm files, found none", dir);
    return false;
  }
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string text{std::istreambuf_iterator<char>(in), {}};
    if (!in.good() && !in.eof()) {
      *error = fmt::format("{}: cannot be read", f.string());
      return false;
    }
    if (!AddFile(f.string(), text, error)) return false;
  }
  return Resolve(error);
}

const LcmStruct* LcmTypes::Find(std::string_view full_name) const {
  const auto it = structs_.find(full_name);
  return it == structs_.end() ? nullptr : &it->second;
}

const LcmStruct* LcmTypes::FindByFingerprint(int64_t fingerprint) const {
  const auto it = by_fingerprint_.find(fingerprint);
  return it == by_fingerprint_.end() ? nullptr : it->second;
}

}  // namespace pevsched
