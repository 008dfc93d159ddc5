#pragma once
// Many agents on one bus inside one process, each on its own thread with its own endpoint: how
// tests run a whole fleet (grid, benchmark, stations) in milliseconds instead of as processes.
//
// Why not LCM's memq://: every lcm_create("memq://") is a queue of its own, so two LCM
// instances in one process never hear each other, and a fleet needs one per agent (each runs its
// own Handle loop on its own thread).
//
// Semantics, as close to LCM as a test needs:
// - Publish() hands the bytes (one shared copy) to every *other* endpoint with a subscription
//   whose regex matches the channel (std::regex_match: anchored, as LCM anchors). An endpoint
//   hears only what was published after it subscribed. Matches are cached per channel name.
// - Handle(timeout_ms) waits (condition variable) at most timeout_ms (< 0: forever) for a
//   message, then dispatches everything queued, on the calling thread, to every matching
//   handler in subscription order. A handler's exception stops the drain and is rethrown.
// - Threads: Publish() may be called from any thread; Subscribe() and Handle() belong to the
//   endpoint's own thread. A ReceivedMessage's bytes are valid during the handler call only.
// - Faults for tests: a seeded drop probability per receiving endpoint (a pure hash of the
//   seed, the receiver, the sender, the channel and the sender's message index on that channel,
//   so a run's losses do not depend on thread timing), a crash (the endpoint goes deaf and mute
//   and its next Publish or Handle throws EndpointCrashed, so the thread unwinds and does
//   nothing more, as a SIGKILLed process), and raw bytes injected from outside (foreign traffic).
//
// The hub must outlive its endpoints.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "transport/bus.hpp"

namespace pevsched {

class InProcessHub;

// Thrown by a crashed endpoint's Publish() and Handle().
struct EndpointCrashed : std::runtime_error {
  explicit EndpointCrashed(int endpoint)
      : std::runtime_error("in-process endpoint " + std::to_string(endpoint) + " crashed") {}
};

class InProcessBus final : public Bus {
 public:
  ~InProcessBus() override;
  InProcessBus(const InProcessBus&) = delete;
  InProcessBus& operator=(const InProcessBus&) = delete;

  bool Publish(const std::string& channel, const void* data, size_t size) override;
  // Throws std::invalid_argument for a bad regex (as LcmBus does).
  void Subscribe(const std::string& channel_regex, MessageHandler handler) override;
  int Handle(int timeout_ms) override;

  // Messages from now on on channels matching `channel_regex` are dropped before they reach
  // this endpoint with the given probability (0 turns it off). Throws std::invalid_argument
  // for a bad regex.
  void SetDrop(double probability, uint64_t seed, const std::string& channel_regex = ".*");
  // Crashes now (from any thread).
  void Crash();
  // Crashes instead of publishing its `count`-th message (1-based) on `channel`: e.g. the
  // gradient channel and 21 kills an agent as it is about to publish gradient(20).
  void CrashAtPublish(const std::string& channel, int64_t count);

  int id() const { return id_; }
  bool crashed() const { return crashed_; }
  int subscriptions() const;  // for tests that wait until an agent listens
  int64_t dropped() const;    // messages the drop model kept from this endpoint

 private:
  friend class InProcessHub;
  InProcessBus(InProcessHub* hub, int id) : hub_(hub), id_(id) {}

  struct Pending {
    std::string channel;
    int64_t receive_utime = 0;
    std::shared_ptr<const std::vector<uint8_t>> bytes;
    std::vector<size_t> handlers;  // indices into subscriptions_, matched on delivery
  };
  struct Subscription {
    std::regex regex;
    MessageHandler handler;
  };
  // Called by the hub from the publisher's thread.
  void Deliver(const std::string& channel, const std::shared_ptr<const std::vector<uint8_t>>& bytes,
               int sender, int64_t index);
  const std::vector<size_t>& MatchesLocked(const std::string& channel);

  InProcessHub* hub_;
  const int id_;
  std::atomic<bool> crashed_{false};

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable ready_;
  std::deque<Subscription> subscriptions_;  // a deque: handlers stay put while others subscribe
  std::map<std::string, std::vector<size_t>> matches_;  // channel -> matching subscriptions
  std::deque<Pending> queue_;
  double drop_probability_ = 0.0;
  uint64_t drop_seed_ = 0;
  std::regex drop_channels_;
  std::map<std::string, bool> drop_matches_;
  int64_t dropped_ = 0;
  // Crash at a publish: the channel and count, and what this endpoint published per channel
  // (also the message index the receivers' drop model hashes).
  std::string crash_channel_;
  int64_t crash_count_ = 0;
  std::map<std::string, int64_t> published_;
};

class InProcessHub {
 public:
  InProcessHub() = default;
  InProcessHub(const InProcessHub&) = delete;
  InProcessHub& operator=(const InProcessHub&) = delete;

  // A new endpoint; ids count from 0 in connection order.
  std::unique_ptr<InProcessBus> Connect();
  // Bytes on `channel` from outside every endpoint (a stranger on the bus, sender id -1).
  void Inject(const std::string& channel, const void* data, size_t size);

 private:
  friend class InProcessBus;
  void Broadcast(int sender, const std::string& channel, const void* data, size_t size, int64_t index);
  void Disconnect(InProcessBus* endpoint);

  std::mutex mutex_;  // guards endpoints_ and next_id_; held while delivering
  std::vector<InProcessBus*> endpoints_;
  int next_id_ = 0;
  int64_t injected_ = 0;
};

}  // namespace pevsched
