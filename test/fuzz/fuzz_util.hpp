#pragma once
// Shared by the libFuzzer harnesses: readers that take a path get the input through one
// scratch file per process (rewritten every execution), and contract violations abort so
// libFuzzer records them as crashes.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "transport/bus.hpp"

namespace pevsched::fuzz {

// The input as a file at a fixed per-process path under $TMPDIR (or /tmp).
inline const std::string& WriteScratch(const uint8_t* data, size_t size, const char* suffix = ".bin") {
  static const std::string path = [&] {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp != nullptr ? tmp : "/tmp") + "/pev_fuzz_" + std::to_string(::getpid()) + suffix;
  }();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

// A property the code under test promises; libFuzzer reports the abort with the input.
inline void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz property violated: %s\n", what);
    std::abort();
  }
}

// A Bus that hands a message straight to the subscribed handlers: what a harness drives.
class DirectBus final : public Bus {
 public:
  bool Publish(const std::string&, const void*, size_t) override { return true; }
  void Subscribe(const std::string& re, MessageHandler h) override { subs_.emplace_back(std::regex(re), std::move(h)); }
  int Handle(int) override { return 0; }
  void Deliver(const std::string& channel, const uint8_t* data, size_t size) {
    for (auto& [re, h] : subs_)
      if (std::regex_match(channel, re)) h(ReceivedMessage{channel, 1, data, size});
  }

 private:
  std::vector<std::pair<std::regex, MessageHandler>> subs_;
};

}  // namespace pevsched::fuzz
