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

}  // namespace pevsched
