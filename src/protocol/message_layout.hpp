#pragma once
// Checks an encoded message's length fields against the buffer before lcm-gen's decoder sees
// it. That decoder resizes each vector to whatever a length field says before checking that
// the bytes are there, so one corrupt length (with a valid fingerprint) could allocate
// gigabytes. The layouts come from lcm-gen's own parse of msgs/*.lcm at build time, so a
// changed .lcm file needs no change here.
#include <cstddef>
#include <string_view>

namespace pevsched {

// True if type_name (as T::getTypeName(), e.g. "gradient_t") is laid out exactly in
// data[0, size): fingerprint, then every field, every length >= 0 and backed by bytes, every
// string's length within the buffer and NUL-terminated with no NUL inside, nothing left over.
// True for a type it does not know.
bool LayoutPlausible(std::string_view type_name, const void* data, size_t size);

// False if the build's layout table could not be parsed (tested, so never in a good build).
bool LayoutTableOk();

}  // namespace pevsched
