// OCPP timestamps: RFC 3339 in UTC (pitfall 6: UTC everywhere). Seconds since the epoch in,
// "2026-12-22T01:45:00Z" out; received ones may carry fractions and an offset.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace pevsched::charger {

std::string FormatUtc(int64_t epoch_s);
// "YYYY-MM-DDTHH:MM:SS[.fff](Z|+hh:mm|-hh:mm)" to epoch seconds (fractions dropped), or nullopt.
std::optional<int64_t> ParseUtc(const std::string& text);
int64_t NowUtc();

}  // namespace pevsched::charger
