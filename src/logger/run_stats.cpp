#include "logger/run_stats.hpp"

#include <array>

#include "pev/agent_problem_t.hpp"
#include "pev/allocation_t.hpp"
#include "pev/benchmark_t.hpp"
#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"
#include "transport/codec.hpp"

namespace pevsched::logger {
namespace {

constexpr size_t kHeaderOffset = 8;  // after the fingerprint
constexpr size_t kHeaderBytes = 8 + 8 + 4 + 4 + 8;

bool IsOurType(int64_t fingerprint) {
  static const std::array<int64_t, 7> kHashes = {
      pev::horizon_t::getHash(),  pev::agent_problem_t::getHash(), pev::gradient_t::getHash(),
      pev::flux_t::getHash(),     pev::allocation_t::getHash(),    pev::plan_t::getHash(),
      pev::benchmark_t::getHash()};
  for (int64_t h : kHashes)
    if (h == fingerprint) return true;
  return false;
}

}  // namespace

std::optional<pev::header_t> PeekHeader(const void* data, size_t size) {
  int64_t fingerprint = 0;
  if (!ReadFingerprint(data, size, &fingerprint) || !IsOurType(fingerprint) ||
      size < kHeaderOffset + kHeaderBytes)
    return std::nullopt;
  pev::header_t h;
  // lcm-gen's own decoder for the nested struct (no fingerprint of its own when nested).
  const auto* p = static_cast<const uint8_t*>(data) + kHeaderOffset;
  if (h._decodeNoHash(p, 0, static_cast<int>(kHeaderBytes)) != static_cast<int>(kHeaderBytes))
    return std::nullopt;
  return h;
}

void RunStats::Add(const std::string& channel, const void* data, size_t size) {
  ChannelStats& c = channels_[channel];
  ++c.messages;
  c.bytes += static_cast<int64_t>(size);
  if (const auto header = PeekHeader(data, size)) {
    ++c.tracked;
    if (!c.seq.Accept(channel, *header)) ++c.duplicates;
  }
}

int64_t RunStats::messages() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.messages;
  return n;
}

int64_t RunStats::bytes() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.bytes;
  return n;
}

int64_t RunStats::seq_gaps() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.seq.missing();
  return n;
}

int64_t RunStats::duplicates() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.duplicates;
  return n;
}

nlohmann::json RunStats::ToJson() const {
  nlohmann::json channels = nlohmann::json::object();
  for (const auto& [name, c] : channels_) {
    channels[name] = {{"messages", c.messages},     {"bytes", c.bytes},
                      {"tracked", c.tracked},       {"seq_gaps", c.seq.missing()},
                      {"duplicates", c.duplicates}};
  }
  return {{"messages", messages()}, {"bytes", bytes()},           {"seq_gaps", seq_gaps()},
          {"duplicates", duplicates()}, {"channels", channels}};
}

}  // namespace pevsched::logger
