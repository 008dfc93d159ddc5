// One LCM message type (PEV_FUZZ_TYPE, set per harness in CMake) through everything a
// receiver runs on untrusted bytes: the layout check, Decode, the receive screen (header,
// finiteness), the shape checks, and the encoder on what decoded.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "fuzz_util.hpp"
#include "protocol/codec.hpp"

namespace {
using Msg = pev::PEV_FUZZ_TYPE;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const bool plausible = LayoutPlausible(Msg::getTypeName(), data, size);
  Msg msg;
  const bool decoded = Decode(data, size, &msg);
  // Decode runs lcm-gen's decoder only on a plausible layout, and lcm-gen's own decoder
  // accepts every exact layout: the two agree.
  int64_t fp = 0;
  if (ReadFingerprint(data, size, &fp) && fp == Msg::getHash())
    fuzz::Check(decoded == plausible, "Decode agrees with LayoutPlausible");
  if (!decoded) return 0;

  if constexpr (!std::is_same_v<Msg, pev::header_t>) {  // header_t is no message of its own
    ReceivedMessage m{"CHANNEL", 0, data, size};
    HeaderFilter filter;
    filter.fleet_id = 1;
    filter.sender_max = 40;
    filter.extra_senders = {-2};
    Msg screened;
    const DropReason r = Screen(m, filter, &screened);
    fuzz::Check(r != DropReason::kUndecodable, "Screen decodes what Decode decodes");
  }
  (void)AllFinite(msg);
  // What decoded re-encodes (when its arrays agree with its lengths) to a message that
  // decodes and re-encodes to the same bytes.
  if (ShapeOk(msg)) {
    const std::vector<uint8_t> once = Encode(msg);
    fuzz::Check(!once.empty() && once.size() == size, "a decoded message re-encodes to its size");
    Msg again;
    fuzz::Check(Decode(once.data(), once.size(), &again), "a re-encoded message decodes");
    fuzz::Check(Encode(again) == once, "encoding is stable");
  }
  return 0;
}
