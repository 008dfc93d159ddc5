#pragma once
#include <chrono>

namespace pevsched {

template <class Done>
bool HandleUntil(Bus& bus, int timeout_ms, Done done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!done()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    bus.Handle(static_cast<int>(std::min<int64_t>(left.count(), 50)));
  }
  return done();
}

template <class Done, class Progress>
bool HandleWhileProgressing(Bus& bus, int quiet_ms, Progress progress, Done done) {
  using Clock = std::chrono::steady_clock;
  auto seen = progress();
  auto quiet_until = Clock::now() + std::chrono::milliseconds(quiet_ms);
  while (!done()) {
    const auto now = Clock::now();
    if (const auto p = progress(); p != seen) {
      seen = p;
      quiet_until = now + std::chrono::milliseconds(quiet_ms);
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(quiet_until - now);
    if (left.count() <= 0) break;
    bus.Handle(static_cast<int>(std::min<int64_t>(left.count(), 50)));
  }
  return done();
}

}  // namespace pevsched
