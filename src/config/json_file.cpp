#include "config/json_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "config/read_file.hpp"

namespace pevsched {
namespace {

std::string Dotted(const JsonFile::Keys& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ".") + k;
  return out;
}

std::pair<int, int> LineColumnAt(const std::string& text, size_t offset) {
  int line = 1, column = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') ++line, column = 1;
    else ++column;
  }
  return {line, column};
}

std::string Shown(const nlohmann::json& v) {
  const std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

}  // namespace

// A token walk over text nlohmann already accepted: a stack of the containers we are in, each
// with its current key (object) or index (array). The first value whose path equals `keys` is
// the answer; the longest prefix of `keys` seen is the fallback for a missing key.
std::pair<int, int> JsonPosition(const std::string& text, const JsonFile::Keys& keys) {
  struct Level {
    bool object;
    bool want_key;
    std::string key;
    size_t index;
  };
  std::vector<Level> stack;
  size_t best_depth = 0, best_at = std::string::npos;
  auto value_starts = [&](size_t at) {
    const size_t depth = stack.size();
    if (depth > keys.size()) return false;
    for (size_t d = 0; d < depth; ++d)
      if ((stack[d].object ? stack[d].key : std::to_string(stack[d].index)) != keys[d]) return false;
    if (best_at == std::string::npos || depth >= best_depth) best_depth = depth, best_at = at;
    return depth == keys.size();
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == ':') continue;
    if (c == ',') {
      if (!stack.empty()) stack.back().object ? void(stack.back().want_key = true) : void(++stack.back().index);
      continue;
    }
    if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
      continue;
    }
    if (c == '"' && !stack.empty() && stack.back().object && stack.back().want_key) {
      std::string key;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\' && i + 1 < text.size()) ++i;
        key += text[i];
      }
      stack.back().key = key;
      stack.back().want_key = false;
      continue;
    }
    if (value_starts(i)) return LineColumnAt(text, i);
    if (c == '{' || c == '[') {
      stack.push_back({c == '{', c == '{', "", 0});
    } else if (c == '"') {
      for (++i; i < text.size() && text[i] != '"'; ++i)
        if (text[i] == '\\') ++i;
    } else {
      while (i + 1 < text.size() && std::string_view(",}] \n\r\t").find(text[i + 1]) == std::string_view::npos) ++i;
    }
  }
  return best_at == std::string::npos ? std::pair<int, int>{0, 0} : LineColumnAt(text, best_at);
}

JsonFile JsonFile::Read(const std::string& path) {
  return Parse(ReadInputFile(path), path);
}

JsonFile JsonFile::Parse(std::string text, std::string name) {
  JsonFile f;
  f.path_ = std::move(name);
  f.text_ = std::move(text);
  try {
    f.root_ = nlohmann::json::parse(f.text_);
  } catch (const nlohmann::json::parse_error& e) {
    const auto [line, column] = LineColumnAt(f.text_, e.byte > 0 ? e.byte - 1 : 0);
    throw ConfigError(f.path_, line, "", std::string("not valid JSON: ") + e.what(), column);
  }
  return f;
}

void JsonFile::Fail(const Keys& keys, const std::string& expected) const {
  const auto [line, column] = JsonPosition(text_, keys);
  throw ConfigError(path_, line, Dotted(keys), expected, column);
}

const nlohmann::json& JsonFile::At(const Keys& keys) const {
  const nlohmann::json* node = &root_;
  for (size_t d = 0; d < keys.size(); ++d) {
    if (node->is_object()) {
      const auto it = node->find(keys[d]);
      if (it == node->end()) Fail(Keys(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(d + 1)), "missing required key");
      node = &*it;
    } else if (node->is_array()) {
      const Keys here(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(d + 1));
      const std::string& key = keys[d];
      if (key.empty() || key.size() > 9 || key.find_first_not_of("0123456789") != std::string::npos)
        Fail(here, "expected an object, found an array");
      const size_t index = std::stoul(key);
      if (index >= node->size()) Fail(keys, "missing entry");
      node = &(*node)[index];
    } else {
      Fail(Keys(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(d)), "expected an object or an array");
    }
  }
  return *node;
}

int64_t JsonFile::Integer(const Keys& keys, int64_t lo, int64_t hi) const {
  const nlohmann::json& v = At(keys);
  const std::string range = fmt::format("expected an integer in [{}, {}]", lo, hi);
  if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)))
    Fail(keys, range + ", got " + Shown(v));
  const int64_t x = v.get<int64_t>();
  if (x < lo || x > hi) Fail(keys, range + ", got " + Shown(v));
  return x;
}

double JsonFile::Number(const Keys& keys, double lo, double hi, const std::string& unit) const {
  const nlohmann::json& v = At(keys);
  const std::string range = fmt::format("expected a finite number in [{}, {}]{}", lo, hi, unit.empty() ? "" : " " + unit);
  if (!v.is_number()) Fail(keys, range + ", got " + Shown(v));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) Fail(keys, range + ", got " + Shown(v));
  return x;
}

std::string JsonFile::String(const Keys& keys) const {
  const nlohmann::json& v = At(keys);
  if (!v.is_string()) Fail(keys, "expected a string, got " + Shown(v));
  return v.get<std::string>();
}

bool JsonFile::Boolean(const Keys& keys) const {
  const nlohmann::json& v = At(keys);
  if (!v.is_boolean()) Fail(keys, "true or false");
  return v.get<bool>();
}

const nlohmann::json& JsonFile::Object(const Keys& keys, const std::set<std::string>& allowed) const {
  const nlohmann::json& v = At(keys);
  if (!v.is_object()) Fail(keys, "expected an object, got " + Shown(v));
  if (!allowed.empty())
    for (const auto& [key, value] : v.items()) {
      Keys inner = keys;
      inner.push_back(key);
      if (!allowed.count(key)) Fail(inner, "unknown key");
    }
  return v;
}

}  // namespace pevsched
