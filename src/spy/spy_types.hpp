#pragma once
// pev-spy's view of the LCM types it knows: our eight (built in, lcm-gen's code) and, with
// --types, those read at run time (`extra`, lcm_types.hpp; ours win a fingerprint they share):
// which one a fingerprint names, a decodability check for the table, and a full decode to JSON
// (every field, header included) for --decode.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "pev/header_t.hpp"
#include "spy/lcm_types.hpp"

namespace pevsched {

// The lcm-gen type name ("gradient_t", or "pkg.name" for a run-time type) for a fingerprint;
// empty if the fingerprint is unknown.
std::string_view TypeNameForHash(int64_t hash, const LcmTypes* extra = nullptr);

// "?? 0123456789abcdef": how the table shows a fingerprint it does not know.
std::string UnknownTypeLabel(int64_t hash);

// Fingerprint known and the bytes are that type exactly, or that type and the fleet's auth
// trailer (as Decode accepts). Ours: the length fields fit (LayoutPlausible), no allocation and
// no full decode; run-time types: walked without building JSON. For the table, which counts.
bool CheaplyDecodable(int64_t hash, const void* data, size_t size, const LcmTypes* extra = nullptr);

// Full decode into *out (every field), and the message's header into *header (header_t itself
// is its own header; a run-time type's member `header` if it has header_t's integer fields),
// *has_header saying whether there was one. False for unknown or undecodable bytes.
bool DecodeToJson(const void* data, size_t size, nlohmann::json* out, pev::header_t* header,
                  const LcmTypes* extra = nullptr, bool* has_header = nullptr);

}  // namespace pevsched
