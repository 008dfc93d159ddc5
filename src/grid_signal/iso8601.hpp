#pragma once
// ISO 8601 as OpenADR 3 writes it (docs/openadr.md "Events"): durations such as "PT15M",
// "P1DT2H" or "PT0.5H", and RFC 3339 date-times such as "2023-06-05T14:00:00Z" or
// "2023-06-05T16:00:00+02:00". Pure functions: no clock.
#include <cstdint>
#include <string>

namespace pevsched {

// Seconds of `text`, a duration PnW, PnDTnHnMnS (every part optional, at least one present, the
// last one may be fractional). Years and months are refused: their length depends on the date.
// Returns false with *error naming what was expected.
bool ParseIsoDuration(const std::string& text, double* seconds, std::string* error);

// Seconds since 1970-01-01T00:00Z of `text`, YYYY-MM-DDTHH:MM:SS[.fff](Z|+HH:MM|-HH:MM).
bool ParseIsoDateTime(const std::string& text, double* unix_s, std::string* error);

// "YYYY-MM-DDTHH:MM:SSZ" of whole seconds since the epoch.
std::string FormatIsoDateTime(int64_t unix_s);

}  // namespace pevsched
