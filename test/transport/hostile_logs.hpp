#pragma once
// Hostile LCM event logs for the log tools' tests (issue 11 §5): well-framed events whose
// messages claim huge senders, horizons or sizes. The tools run on them through RunArgv
// (support/process.hpp), which reports the exit code and peak memory. Work is bounded by sizes
// and counts in these tests, never by seconds.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "protocol/codec.hpp"
#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/process.hpp"
#include "transport/event_log.hpp"
#include "protocol/signal_record.hpp"

namespace pevsched::testing {

inline pev::header_t HostileHeader(int32_t sender, int32_t iteration, int64_t horizon = 64) {
  pev::header_t h{};
  h.fleet_id = 1;
  h.horizon_id = horizon;
  h.sender_id = sender;
  h.iteration = iteration;
  return h;
}

// A gradient claiming `slots` slots but carrying `num_active` values (lean, as the fleet sends).
inline pev::gradient_t HostileGradient(int32_t sender, int32_t iteration, int32_t slots, int32_t num_active) {
  pev::gradient_t g{};
  g.header = HostileHeader(sender, iteration);
  g.slots = slots;
  g.num_active = num_active;
  g.z.assign(static_cast<size_t>(num_active), 0.5);
  g.x.assign(static_cast<size_t>(num_active), 1.5);
  g.criterion = "";
  return g;
}

inline pev::horizon_t HostileHorizon(int32_t stations, int32_t slots) {
  pev::horizon_t h{};
  h.header = HostileHeader(stations, 0);
  h.slots = slots;
  h.available_kw.assign(static_cast<size_t>(slots), 100.0);
  h.stations = stations;
  h.start = 1;
  h.present.assign(static_cast<size_t>(stations), 1);
  SetSignalRecord({}, &h);
  return h;
}

template <class T>
bool WriteMessage(LogWriter& w, const std::string& channel, int64_t t_us, const T& msg) {
  const std::vector<uint8_t> bytes = Encode(msg);
  return !bytes.empty() && w.Write(channel, t_us, bytes.data(), bytes.size());
}

// One event whose header claims `data_len` payload bytes, the file extended (sparsely) to hold
// them: a well-framed log that a reader trusting the length would read into memory.
inline bool WriteSparseEvent(const std::filesystem::path& p, int32_t data_len) {
  const std::string channel = "PEV_GRADIENT";
  std::vector<uint8_t> h = {0xED, 0xA1, 0xDA, 0x01};
  auto be = [&](uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) h.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  be(0, 8);  // event number
  be(1000, 8);  // timestamp
  be(channel.size(), 4);
  be(static_cast<uint32_t>(data_len), 4);
  h.insert(h.end(), channel.begin(), channel.end());
  const std::vector<uint8_t> fp = Encode(HostileGradient(0, 0, 1, 1));  // a real fingerprint
  h.insert(h.end(), fp.begin(), fp.begin() + 8);
  FILE* f = std::fopen(p.c_str(), "wb");
  if (f == nullptr) return false;
  bool ok = std::fwrite(h.data(), 1, h.size(), f) == h.size();
  ok = std::fclose(f) == 0 && ok;
  const auto total = static_cast<off_t>(h.size() - 8) + data_len;
  return ok && ::truncate(p.c_str(), total) == 0;
}

}  // namespace pevsched::testing
