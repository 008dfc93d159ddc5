#pragma once
// Authentication as a layer under any Bus (docs/security.md "Security"): AuthBus seals every message it
// publishes with the sender's MAC trailer (auth_envelope.hpp) and, before a subscriber sees a
// byte, verifies what it receives, in this order:
//   1. a trailer is there                                   else bad_mac
//   2. its sender may speak on the channel (AuthPolicy)     else unauthorised_sender
//   3. the MAC is that sender's                             else bad_mac
//   4. the payload's header.sender_id is that sender        else unauthorised_sender
//   5. the run nonce is this run's                          else replayed (unknown_run if none yet)
//   6. the sequence number is new (a 64-wide window)        else replayed
// A dropped message is counted and never reaches a handler, so it cannot occupy a slot a real
// one needs. Handlers get the payload alone: the bytes an unauthenticated bus would deliver.
//
// The run: the authority (the grid) draws a random nonce when its AuthBus is made; everyone
// else adopts the nonce of the newest authenticated message from the authority stamped no
// earlier than their own start and no later than now (each with max_clock_skew of slack), and
// seals with it from then on. Until then they publish nothing (Publish returns false). An old
// run's messages carry another nonce, and a recording of an earlier run replayed now carries
// stamps from before this process started, so neither is accepted. Clocks must agree within
// max_clock_skew (NTP does).
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "transport/auth_envelope.hpp"
#include "transport/bus.hpp"
#include "transport/drop_reason.hpp"
#include "transport/seq_tracker.hpp"

namespace pevsched {

struct AuthPolicy {
  int32_t self = 0;       // our sender id: we seal with its key
  int32_t authority = 0;  // the sender whose nonce defines the run
  // Whether `sender` may publish on `channel`; empty allows everyone.
  std::function<bool(const std::string& channel, int32_t sender)> may_send;
  int64_t max_clock_skew_us = 2'000'000;
  // Wall clock in µs since the epoch (tests move it).
  std::function<int64_t()> clock_us = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch()).count();
  };
};

class AuthBus final : public Bus {
 public:
  // Wraps `inner`, which must outlive this; the second form owns it.
  AuthBus(Bus& inner, const FleetSecret& secret, AuthPolicy policy);
  AuthBus(std::unique_ptr<Bus> inner, const FleetSecret& secret, AuthPolicy policy);

  bool Publish(const std::string& channel, const void* data, size_t size) override;
  void Subscribe(const std::string& channel_regex, MessageHandler handler) override;
  int Handle(int timeout_ms) override { return inner_->Handle(timeout_ms); }
  DropCounters TransportDrops() const override;

  // The run's nonce, once known (the authority's from the start).
  const std::optional<RunNonce>& run() const { return run_; }
  int64_t verified() const { return verified_; }

 private:
  // kNone if `m` may be delivered; view->payload then holds the bytes without the trailer.
  DropReason Verify(const ReceivedMessage& m, SealedView* view);

  std::unique_ptr<Bus> owned_;
  Bus* inner_;
  AuthPolicy policy_;
  SenderKeys keys_;
  int64_t start_utime_ = 0;  // when this bus was made: no run stamped earlier is ours
  std::optional<RunNonce> run_;
  int64_t run_utime_ = 0;  // the stamp of the authority message the nonce was adopted from
  int64_t next_seq_ = 0;
  SeqTracker windows_;
  DropCounters drops_;
  int64_t verified_ = 0;
};

}  // namespace pevsched
