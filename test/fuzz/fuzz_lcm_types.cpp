// pev-spy --types on arbitrary .lcm text, then the generic decoder on arbitrary bytes of each
// type it defined: an error or a type, never a crash, and the walk-only and JSON decodes agree.
// Input: the .lcm text, optionally a NUL, then the message body (its fingerprint is prepended).
#include <cstring>
#include <string_view>

#include "fuzz_util.hpp"
#include "spy/lcm_types.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const auto* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const size_t text_size = nul != nullptr ? static_cast<size_t>(nul - data) : size;
  const std::string_view text(reinterpret_cast<const char*>(data), text_size);
  LcmTypes types;
  std::string error;
  if (!types.AddFile("fuzz.lcm", text, &error) || !types.Resolve(&error)) {
    fuzz::Check(error.rfind("fuzz.lcm:", 0) == 0, "an error names the file");
    return 0;
  }
  const size_t body = nul != nullptr ? size - text_size - 1 : 0;
  for (const auto& [name, s] : types.structs()) {
    fuzz::Check(types.FindByFingerprint(s.fingerprint) != nullptr, "every type found by its fingerprint");
    std::vector<uint8_t> msg(8 + body);
    for (int b = 0; b < 8; ++b) msg[static_cast<size_t>(b)] = static_cast<uint8_t>(static_cast<uint64_t>(s.fingerprint) >> (56 - 8 * b));
    if (body > 0) std::memcpy(msg.data() + 8, nul + 1, body);
    nlohmann::json out;
    const bool walked = types.Decode(msg.data(), msg.size(), nullptr);
    const bool decoded = types.Decode(msg.data(), msg.size(), &out);
    fuzz::Check(walked == decoded, "the walk and the decode agree");
    if (decoded) (void)out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  return 0;
}
