#include "transport/auth_bus.hpp"

#include <algorithm>
#include <stdexcept>

#include <sodium.h>

namespace pevsched {
namespace {

// The header's sender_id: after the 8-byte fingerprint, header_t's fleet_id and horizon_id
// (a nested struct has no fingerprint of its own), big-endian. Every fleet message starts
// with a header_t.
constexpr size_t kSenderOffset = 8 + 8 + 8;

// Verify's verdict for a message that carries no tag for us: not ours to check, not a fault.
constexpr DropReason kNotOurs = DropReason::kCount;

bool HeaderSender(const SealedView& v, int32_t* out) {
  if (v.payload_size < kSenderOffset + 4) return false;
  const uint8_t* b = v.payload + kSenderOffset;
  *out = static_cast<int32_t>((uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) |
                              uint32_t{b[3]});
  return true;
}

}  // namespace

AuthBus::AuthBus(Bus& inner, PartyKeys keys, AuthPolicy policy)
    : inner_(&inner), keys_(std::move(keys)), policy_(std::move(policy)) {
  if (!SodiumReady()) throw std::runtime_error("libsodium could not be initialised");
  start_utime_ = policy_.clock_us();
  if (policy_.self == policy_.authority) {
    RunNonce nonce;
    randombytes_buf(nonce.data(), nonce.size());
    run_ = nonce;
  }
}

AuthBus::AuthBus(std::unique_ptr<Bus> inner, PartyKeys keys, AuthPolicy policy)
    : AuthBus(*inner, std::move(keys), std::move(policy)) {
  owned_ = std::move(inner);
}

bool AuthBus::IsRevoked(int32_t station) const {
  return std::find(keys_.revoked.begin(), keys_.revoked.end(), station) != keys_.revoked.end();
}

std::vector<std::pair<int32_t, const PairKey*>> AuthBus::Receivers(const std::string& channel) const {
  std::vector<int32_t> ids;
  if (policy_.audience) {
    ids = policy_.audience(channel);
  } else {
    for (int32_t p = 0; p <= keys_.stations; ++p) ids.push_back(p);
  }
  std::vector<std::pair<int32_t, const PairKey*>> out;
  out.reserve(ids.size());
  for (int32_t id : ids)
    if (const PairKey* key = keys_.With(id)) out.emplace_back(id, key);
  return out;
}

bool AuthBus::Publish(const std::string& channel, const void* data, size_t size) {
  // Nobody would accept it: we do not know the run yet, or the grid has revoked us.
  if (!run_ || IsRevoked(policy_.self)) return false;
  const TrailerFields f{*run_, next_seq_++, policy_.clock_us(), policy_.self, keys_.epoch};
  std::vector<uint8_t> sealed;
  if (policy_.is_signed && policy_.is_signed(channel)) {
    if (!keys_.grid_secret) return false;  // only the grid's file can sign
    sealed = SealSigned(channel, data, size, f, keys_.revoked, *keys_.grid_secret);
  } else {
    sealed = SealMacs(channel, data, size, f, Receivers(channel));
  }
  return inner_->Publish(channel, sealed.data(), sealed.size());
}

void AuthBus::Subscribe(const std::string& channel_regex, MessageHandler handler) {
  inner_->Subscribe(channel_regex, [this, handler = std::move(handler)](const ReceivedMessage& m) {
    SealedView view;
    const DropReason r = Verify(m, &view);
    if (r == kNotOurs) return (void)++unaddressed_;
    if (r != DropReason::kNone) return drops_.Add(r);
    ++verified_;
    ReceivedMessage inner = m;
    inner.data = view.payload;
    inner.size = view.payload_size;
    handler(inner);
  });
}

// Step 4: the signature on a signed channel, else the tag addressed to us.
DropReason AuthBus::Authenticate(const std::string& channel, const SealedView& v) {
  if (policy_.is_signed && policy_.is_signed(channel))
    return SignatureValid(channel, v, keys_.grid_public) ? DropReason::kNone : DropReason::kBadMac;
  if (v.kind != SealKind::kMacs) return DropReason::kBadMac;
  const PairKey* key = keys_.With(v.fields.sender);
  if (key == nullptr) return v.fields.sender == keys_.party ? kNotOurs : DropReason::kBadMac;
  switch (CheckTag(channel, v, keys_.party, *key)) {
    case TagCheck::kValid: return DropReason::kNone;
    case TagCheck::kNotAddressed: return kNotOurs;
    case TagCheck::kInvalid: break;
  }
  return DropReason::kBadMac;
}

// Step 6: the run, adopted from the authority's newest authenticated message.
DropReason AuthBus::CheckRun(const SealedView& v) {
  if (run_ && v.fields.nonce == *run_) return DropReason::kNone;
  const int64_t stamp = v.fields.utime, slack = policy_.max_clock_skew_us;
  const bool adoptable = v.fields.sender == policy_.authority && policy_.self != policy_.authority &&
                         stamp > run_utime_ && stamp >= start_utime_ - slack && stamp <= policy_.clock_us() + slack;
  if (!adoptable) return run_ ? DropReason::kReplayed : DropReason::kUnknownRun;
  run_ = v.fields.nonce;
  run_utime_ = stamp;
  windows_.Clear();  // sequence numbers are per run
  return DropReason::kNone;
}

DropReason AuthBus::Verify(const ReceivedMessage& m, SealedView* v) {
  if (!SplitSealed(m.data, m.size, v)) return DropReason::kBadMac;
  const int32_t sender = v->fields.sender;
  if (policy_.may_send && !policy_.may_send(m.channel, sender)) return DropReason::kUnauthorisedSender;
  if (v->fields.epoch != keys_.epoch || IsRevoked(sender)) return DropReason::kRevoked;
  if (const DropReason r = Authenticate(m.channel, *v); r != DropReason::kNone) return r;
  int32_t claimed = 0;
  if (!HeaderSender(*v, &claimed) || claimed != sender) return DropReason::kUnauthorisedSender;
  if (const DropReason r = CheckRun(*v); r != DropReason::kNone) return r;
  if (!windows_.Accept(m.channel, sender, v->fields.seq)) return DropReason::kReplayed;
  // The grid's newest signed word on who is revoked (the grid keeps its own file's).
  if (v->kind == SealKind::kSigned && !keys_.IsGrid() && v->fields.utime > revoked_utime_) {
    keys_.revoked = SignedRevocations(*v);
    revoked_utime_ = v->fields.utime;
  }
  return DropReason::kNone;
}

DropCounters AuthBus::TransportDrops() const {
  DropCounters all = drops_;
  all += inner_->TransportDrops();
  return all;
}

}  // namespace pevsched
