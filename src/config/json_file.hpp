#pragma once
// A JSON file read strictly, like ConfigNode reads YAML: every error is a ConfigError naming
// the file, the line and column of the offending value, its key path (`committed.70.power_kw`)
// and what was expected. The state files and day.json are read through it, so a corrupt or
// hostile file is bad input (exit 2) with a message a user can act on.
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config_error.hpp"

namespace pevsched {

class JsonFile {
 public:
  using Keys = std::vector<std::string>;  // object keys and array indices, outermost first

  // Throws ConfigError if the file cannot be opened or is not JSON (at the parse error's line).
  static JsonFile Read(const std::string& path);
  // The same from text; `name` stands for the file in errors.
  static JsonFile Parse(std::string text, std::string name);

  const std::string& path() const { return path_; }
  const nlohmann::json& root() const { return root_; }

  // The value at `keys`; throws naming the key if it is missing.
  const nlohmann::json& At(const Keys& keys) const;
  // An integer in [lo, hi] (JSON integers only: 7.0 and "7" are refused).
  int64_t Integer(const Keys& keys, int64_t lo, int64_t hi) const;
  // A finite number in [lo, hi]; `unit` goes into the message.
  double Number(const Keys& keys, double lo, double hi, const std::string& unit) const;
  // A string.
  std::string String(const Keys& keys) const;
  // true or false (JSON booleans only).
  bool Boolean(const Keys& keys) const;
  // The object at `keys` (an empty Keys: the root), with no key outside `allowed`.
  const nlohmann::json& Object(const Keys& keys, const std::set<std::string>& allowed) const;

  [[noreturn]] void Fail(const Keys& keys, const std::string& expected) const;

 private:
  std::string path_, text_;
  nlohmann::json root_;
};

// Line and column (1-based) of the value at `keys` in JSON `text`; of the innermost enclosing
// value that exists when it does not. {0, 0} if text is not JSON enough to find it.
std::pair<int, int> JsonPosition(const std::string& text, const JsonFile::Keys& keys);

}  // namespace pevsched
