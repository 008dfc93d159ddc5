#include "fleet/negotiation_options.hpp"

namespace pevsched {

bool NegotiationOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (round_timeout_ms < 1) return fail("round timeout must be >= 1 ms");
  if (dead_after_ms < 1) return fail("dead_after_ms must be >= 1");
  if (grid_dead_after_ms < 1) return fail("grid_dead_after_ms must be >= 1");
  if (heartbeat_ms < 1) return fail("heartbeat_ms must be >= 1");
  if (repeat_floor_ms < 1) return fail("repeat_floor_ms must be >= 1");
  if (stall_ms < 1) return fail("stall_ms must be >= 1");
  if (startup_timeout_ms < 1) return fail("start-up timeout must be >= 1 ms");
  if (!(loss_probability >= 0.0 && loss_probability < 1.0)) return fail("loss must be in [0, 1)");
  return true;
}

}  // namespace pevsched
