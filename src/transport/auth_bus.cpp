#include "transport/auth_bus.hpp"

#include <stdexcept>

#include <sodium.h>

namespace pevsched {
namespace {

// The header's sender_id: after the 8-byte fingerprint, header_t's fleet_id and horizon_id
// (a nested struct has no fingerprint of its own), big-endian. Every fleet message starts
// with a header_t.
constexpr size_t kSenderOffset = 8 + 8 + 8;

bool HeaderSender(const SealedView& v, int32_t* out) {
  if (v.payload_size < kSenderOffset + 4) return false;
  const uint8_t* b = v.payload + kSenderOffset;
  *out = static_cast<int32_t>((uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) |
                              uint32_t{b[3]});
  return true;
}

}  // namespace

AuthBus::AuthBus(Bus& inner, const FleetSecret& secret, AuthPolicy policy)
    : inner_(&inner), policy_(std::move(policy)), keys_(secret) {
  if (!SodiumReady()) throw std::runtime_error("libsodium could not be initialised");
  start_utime_ = policy_.clock_us();
  if (policy_.self == policy_.authority) {
    RunNonce nonce;
    randombytes_buf(nonce.data(), nonce.size());
    run_ = nonce;
  }
}

AuthBus::AuthBus(std::unique_ptr<Bus> inner, const FleetSecret& secret, AuthPolicy policy)
    : AuthBus(*inner, secret, std::move(policy)) {
  owned_ = std::move(inner);
}

bool AuthBus::Publish(const std::string& channel, const void* data, size_t size) {
  if (!run_) return false;  // nobody would accept it: we do not know the run yet
  TrailerFields f;
  f.nonce = *run_;
  f.seq = next_seq_++;
  f.utime = policy_.clock_us();
  f.sender = policy_.self;
  const std::vector<uint8_t> sealed = Seal(channel, data, size, f, keys_.For(policy_.self));
  return inner_->Publish(channel, sealed.data(), sealed.size());
}

void AuthBus::Subscribe(const std::string& channel_regex, MessageHandler handler) {
  inner_->Subscribe(channel_regex, [this, handler = std::move(handler)](const ReceivedMessage& m) {
    SealedView view;
    if (const DropReason r = Verify(m, &view); r != DropReason::kNone) return drops_.Add(r);
    ++verified_;
    ReceivedMessage inner = m;
    inner.data = view.payload;
    inner.size = view.payload_size;
    handler(inner);
  });
}

DropReason AuthBus::Verify(const ReceivedMessage& m, SealedView* v) {
  if (!SplitSealed(m.data, m.size, v)) return DropReason::kBadMac;
  const int32_t sender = v->fields.sender;
  if (policy_.may_send && !policy_.may_send(m.channel, sender)) return DropReason::kUnauthorisedSender;
  if (!MacValid(m.channel, *v, keys_.For(sender))) return DropReason::kBadMac;
  int32_t claimed = 0;
  if (!HeaderSender(*v, &claimed) || claimed != sender) return DropReason::kUnauthorisedSender;
  if (!run_ || v->fields.nonce != *run_) {
    const int64_t stamp = v->fields.utime, slack = policy_.max_clock_skew_us;
    const bool adoptable = sender == policy_.authority && policy_.self != policy_.authority &&
                           stamp > run_utime_ && stamp >= start_utime_ - slack &&
                           stamp <= policy_.clock_us() + slack;
    if (!adoptable) return run_ ? DropReason::kReplayed : DropReason::kUnknownRun;
    run_ = v->fields.nonce;
    run_utime_ = v->fields.utime;
    windows_.Clear();  // sequence numbers are per run
  }
  if (!windows_.Accept(m.channel, sender, v->fields.seq)) return DropReason::kReplayed;
  return DropReason::kNone;
}

DropCounters AuthBus::TransportDrops() const {
  DropCounters all = drops_;
  all += inner_->TransportDrops();
  return all;
}

}  // namespace pevsched
