// AuthBus's receive checks (docs/security.md "Security") on arbitrary bytes: the input's first byte picks
// the channel, the rest arrives as one datagram. Nothing may crash, and nothing may reach a
// handler unless it carries a valid tag under station 1's keys or the grid's signature, which no input the fuzzer can
// make does: every delivery is a finding. Seeds: the encoded gradients (unsealed).
#include <functional>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_util.hpp"
#include "transport/auth_bus.hpp"

namespace {

using namespace pevsched;
using pevsched::fuzz::DirectBus;

const char* const kChannels[] = {"PEV_GRADIENT", "PEV_PLAN", "PEV_HORIZON", "PEV_OTHER"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const PartyKeys keys = DealFleetKeys(5, 1)[1];
  DirectBus raw;
  AuthPolicy policy;
  policy.self = 1;
  policy.authority = 5;
  policy.may_send = [](const std::string& channel, int32_t sender) {
    return channel == "PEV_GRADIENT" ? sender >= 0 && sender <= 5 : sender == 5;
  };
  policy.is_signed = [](const std::string& channel) { return channel != "PEV_GRADIENT"; };
  AuthBus bus(raw, keys, policy);
  int delivered = 0;
  for (const char* ch : kChannels) bus.Subscribe(std::string("^") + ch + "$", [&](const ReceivedMessage&) { ++delivered; });
  raw.Deliver(kChannels[data[0] % 4], data + 1, size - 1);
  const int64_t dropped =
      bus.TransportDrops().total() + bus.TransportDrops().Get(DropReason::kUnknownRun) + bus.unaddressed();
  pevsched::fuzz::Check(delivered == 0, "no datagram without the key's MAC reaches a handler");
  pevsched::fuzz::Check(dropped == 1, "every datagram is dropped once, by one reason");
  return 0;
}
