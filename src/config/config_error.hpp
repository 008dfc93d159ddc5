#pragma once
// A config, data or state-file error: names the file, the line (and the column where the
// reader knows it), the key and what was expected.
// Tools catch it at the top and exit with code 2.
#include <stdexcept>
#include <string>

namespace pevsched {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, std::string expected, int column = 0);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_;
};

}  // namespace pevsched
