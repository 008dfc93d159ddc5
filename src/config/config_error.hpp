#pragma once
// A config or command-line error: names the file, the line, the key and what was expected.
// Tools catch it at the top and exit with code 2.
#include <stdexcept>
#include <string>

namespace pevsched {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, std::string expected);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

}  // namespace pevsched
