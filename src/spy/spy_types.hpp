#pragma once
// pev-spy's view of our eight LCM types: which one a fingerprint names, a cheap decodability
// check for the table, and a full decode to JSON (every field, header included) for --decode.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "pev/header_t.hpp"

namespace pevsched {

// The lcm-gen type name ("gradient_t") for a fingerprint; empty if it is none of ours.
std::string_view TypeNameForHash(int64_t hash);

// "?? 0123456789abcdef": how the table shows a fingerprint it does not know.
std::string UnknownTypeLabel(int64_t hash);

// Fingerprint known and the length fields fit the buffer exactly (LayoutPlausible): no
// allocation, no full decode. For the table, which only counts.
bool CheaplyDecodable(int64_t hash, const void* data, size_t size);

// Full decode of one of our types into *out (every field), and its header into *header
// (header_t itself is its own header). False for unknown or undecodable bytes.
bool DecodeToJson(const void* data, size_t size, nlohmann::json* out, pev::header_t* header);

}  // namespace pevsched
