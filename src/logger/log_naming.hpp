#pragma once
// pev-logger's file names, with lcm-logger's rules (LCM's lcm_logger.c, open_logfile): FILE is
// run through strftime only with -s; -i appends ".NN", the first number whose file does not
// exist, counting from 00 again whenever the strftime result changes; without -i an existing
// file is refused unless -f (overwrite) or -a (append). No FILE at all means
// "lcmlog-%Y-%m-%d" with -s and -i.
#include <ctime>
#include <optional>
#include <string>

namespace pevsched::logger {

inline constexpr const char* kDefaultLogName = "lcmlog-%Y-%m-%d";

struct NamingOptions {
  std::string file = kDefaultLogName;
  bool strftime = false;   // -s
  bool increment = false;  // -i
  bool force = false;      // -f
  bool append = false;     // -a
};

// FILE through strftime (local time at t); empty if strftime fails (an over-long result).
std::string Strftime(const std::string& pattern, std::time_t t);

class LogNamer {
 public:
  explicit LogNamer(NamingOptions options) : options_(std::move(options)) {}
  // The next file to open at time t, or nullopt with *error (refused or unformattable).
  std::optional<std::string> Next(std::time_t t, std::string* error);
  bool append() const { return options_.append; }

 private:
  NamingOptions options_;
  std::string prefix_;  // the last strftime result
  int next_number_ = 0;
};

}  // namespace pevsched::logger
