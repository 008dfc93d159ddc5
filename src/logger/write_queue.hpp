#pragma once
// The bounded hand-off between pev-logger's receive thread and its writer thread. The receive
// thread must never block (a blocked LCM handle loop lets the kernel buffer overflow, losing
// messages silently), so a full queue drops the message and counts it instead. The bound is in
// bytes of unwritten messages, as lcm-logger's -m/--max-unwritten-mb.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

namespace pevsched::logger {

struct Item {
  std::string channel;
  int64_t utime = 0;
  std::vector<uint8_t> data;
};

class WriteQueue {
 public:
  explicit WriteQueue(int64_t max_bytes) : max_bytes_(max_bytes) {}

  static int64_t Bytes(const Item& item) {
    return static_cast<int64_t>(sizeof(Item) + item.channel.size() + item.data.size());
  }

  // False (and counted) if the queue is full.
  bool Push(Item item) {
    const int64_t bytes = Bytes(item);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (bytes_ + bytes > max_bytes_) {
        ++drops_;
        return false;
      }
      bytes_ += bytes;
      items_.push_back(std::move(item));
      max_depth_ = std::max(max_depth_, items_.size());
    }
    cv_.notify_one();
    return true;
  }

  void Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_one();
  }

  // Swaps out everything queued, waiting up to `wait` for something to arrive. *finished is
  // set once Finish() was called and nothing is left.
  void Take(std::chrono::milliseconds wait, std::deque<Item>* batch, bool* finished) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, wait, [&] { return !items_.empty() || done_; });
    batch->clear();
    batch->swap(items_);
    for (const Item& item : *batch) bytes_ -= Bytes(item);
    *finished = done_ && batch->empty();
  }

  int64_t drops() {
    std::lock_guard<std::mutex> lock(mutex_);
    return drops_;
  }
  size_t max_depth() {
    std::lock_guard<std::mutex> lock(mutex_);
    return max_depth_;
  }

 private:
  const int64_t max_bytes_;
  int64_t bytes_ = 0;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Item> items_;
  size_t max_depth_ = 0;
  int64_t drops_ = 0;
  bool done_ = false;
};

}  // namespace pevsched::logger
