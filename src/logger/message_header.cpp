#include "logger/message_header.hpp"

#include <array>

#include "pev/agent_problem_t.hpp"
#include "pev/allocation_t.hpp"
#include "pev/benchmark_t.hpp"
#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"
#include "protocol/codec.hpp"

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

bool IsPerIterationType(const void* data, size_t size) {
  int64_t fingerprint = 0;
  return ReadFingerprint(data, size, &fingerprint) &&
         (fingerprint == pev::gradient_t::getHash() || fingerprint == pev::flux_t::getHash());
}

}  // namespace pevsched::logger
