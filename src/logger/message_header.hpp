#pragma once
// What pev-logger reads of a message without decoding it: the header of our pev types, found
// by the 8-byte fingerprint and read at its fixed offset (every type's first field is
// header_t, encoded right after the fingerprint). Reading 40 bytes instead of decoding the
// whole message keeps the writer thread cheap at full rate.
#include <cstddef>
#include <optional>

#include "pev/header_t.hpp"

namespace pevsched::logger {

std::optional<pev::header_t> PeekHeader(const void* data, size_t size);

// True for the types a fleet sends every iteration (gradient_t, flux_t): the bulk of a log,
// and what a lean log thins out. Everything else is sent once or a few times per horizon.
bool IsPerIterationType(const void* data, size_t size);

}  // namespace pevsched::logger
