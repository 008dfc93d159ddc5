#pragma once
// Authentication as a layer under any Bus (docs/security.md "Security"): AuthBus seals every
// message it publishes (auth_envelope.hpp) and, before a subscriber sees a byte, verifies what
// it receives, in this order:
//   1. a trailer is there                                           else bad_mac
//   2. its sender may speak on the channel (AuthPolicy)             else unauthorised_sender
//   3. its key epoch is ours and its sender is not revoked          else revoked
//   4. on a signed channel, the grid's signature; elsewhere the tag
//      addressed to us under the key we share with the sender        else bad_mac
//      (a message with no tag for us is not ours: dropped, not counted as a fault)
//   5. the payload's header.sender_id is that sender                else unauthorised_sender
//   6. the run nonce is this run's                  else replayed (unknown_run if none yet)
//   7. the sequence number is new (a 64-wide window)                else replayed
// Nothing a message says is believed before step 4: a forgery cannot move a replay window,
// adopt a run or revoke anyone. A dropped message is counted and never reaches a handler.
// Handlers get the payload alone: the bytes an unauthenticated bus would deliver.
//
// The run: the authority (the grid) draws a random nonce when its AuthBus is made; everyone
// else adopts the nonce of the newest authenticated message from the authority stamped no
// earlier than their own start and no later than now (each with max_clock_skew of slack), and
// seals with it from then on. Until then they publish nothing (Publish returns false).
//
// Revocation: the grid refuses the stations its key file revokes, and signs that list into
// every message it signs; a station adopts the newest signed list, refuses the stations on it
// and, if it is on it itself, publishes nothing more.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "transport/auth_envelope.hpp"
#include "transport/bus.hpp"
#include "transport/drop_reason.hpp"
#include "transport/seq_tracker.hpp"
#include "transport/fleet_key.hpp"

namespace pevsched {

struct AuthPolicy {
  int32_t self = 0;       // our sender id (the benchmark seals as itself with the grid's file)
  int32_t authority = 0;  // the sender whose nonce defines the run, and whose key signs
  // Whether `sender` may publish on `channel`; empty allows everyone.
  std::function<bool(const std::string& channel, int32_t sender)> may_send;
  // Channels sealed with the grid's signature instead of pairwise tags; empty: none.
  std::function<bool(const std::string& channel)> is_signed;
  // The parties a message of ours on `channel` is addressed to; empty: every party 0..n.
  std::function<std::vector<int32_t>(const std::string& channel)> audience;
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
  AuthBus(Bus& inner, PartyKeys keys, AuthPolicy policy);
  AuthBus(std::unique_ptr<Bus> inner, PartyKeys keys, AuthPolicy policy);

  bool Publish(const std::string& channel, const void* data, size_t size) override;
  void Subscribe(const std::string& channel_regex, MessageHandler handler) override;
  int Handle(int timeout_ms) override { return inner_->Handle(timeout_ms); }
  DropCounters TransportDrops() const override;

  // The run's nonce, once known (the authority's from the start).
  const std::optional<RunNonce>& run() const { return run_; }
  int64_t verified() const { return verified_; }
  // Messages with no tag for us (our own heard back, or another's edge): not faults.
  int64_t unaddressed() const { return unaddressed_; }
  // Whether the grid's newest signed list (or, at the grid, its file) revokes `station`.
  bool IsRevoked(int32_t station) const;

 private:
  // kNone if `m` may be delivered; view->payload then holds the bytes without the trailer.
  DropReason Verify(const ReceivedMessage& m, SealedView* view);
  DropReason Authenticate(const std::string& channel, const SealedView& v);
  DropReason CheckRun(const SealedView& v);
  std::vector<std::pair<int32_t, const PairKey*>> Receivers(const std::string& channel) const;

  std::unique_ptr<Bus> owned_;
  Bus* inner_;
  PartyKeys keys_;
  AuthPolicy policy_;
  int64_t start_utime_ = 0;  // when this bus was made: no run stamped earlier is ours
  std::optional<RunNonce> run_;
  int64_t run_utime_ = 0;  // the stamp of the authority message the nonce was adopted from
  int64_t revoked_utime_ = 0;  // the stamp of the signed message the revocation list came from
  int64_t next_seq_ = 0;
  SeqTracker windows_;
  DropCounters drops_;
  int64_t verified_ = 0, unaddressed_ = 0;
};

}  // namespace pevsched
