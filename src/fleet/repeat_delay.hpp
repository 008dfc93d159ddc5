#pragma once
// How long an agent waits before it repeats its own latest messages (README "Fleet", loss).
// Like TCP's retransmission timer: twice the median of recent response times, within
// [floor, cap], growing by half after each repeat within one wait. A response time is measured
// from the agent's last transmission (its message or its latest repeat) to the moment the wait
// completed. Measuring from the last transmission, not from the start of the wait, keeps the
// estimate what a loss-free round takes even when most rounds need a repeat: measured from the
// start, the delay would feed on itself under loss and grow to the cap.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>

namespace pevsched {

class RepeatDelay {
 public:
  using Duration = std::chrono::steady_clock::duration;

  RepeatDelay(Duration floor, Duration cap) : floor_(floor), cap_(std::max(floor, cap)) {}

  void Observe(Duration response) {
    samples_[next_++ % samples_.size()] = response;
    count_ = std::min(count_ + 1, samples_.size());
  }

  // The delay before the (repeats + 1)-th repeat of one wait.
  Duration Delay(int repeats) const {
    Duration d = cap_ / 4;  // before anything was observed
    if (count_ > 0) {
      std::array<Duration, kWindow> s = samples_;
      std::nth_element(s.begin(), s.begin() + count_ / 2, s.begin() + count_);
      d = 2 * s[count_ / 2];
    }
    for (int r = 0; r < repeats && d < cap_; ++r) d += d / 2;
    return std::clamp(d, floor_, cap_);
  }

 private:
  static constexpr size_t kWindow = 31;
  Duration floor_, cap_;
  std::array<Duration, kWindow> samples_{};
  size_t next_ = 0, count_ = 0;
};

}  // namespace pevsched
