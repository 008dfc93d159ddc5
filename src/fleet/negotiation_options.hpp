#pragma once
// How a fleet process waits for its neighbours, and the seeded message loss tests inject.
#include <cstdint>
#include <string>

namespace pevsched {

struct NegotiationOptions {
  int round_timeout_ms = 2000;  // wait this long for a round's messages before going on
  // A neighbour nothing has been heard from for this long is not waited for (until it is heard
  // again). Time, not rounds: under heavy loss a live but lagging neighbour misses many rounds
  // in a row, and treating it as dead would let the others race ahead without it.
  int dead_after_ms = 3000;
  int startup_timeout_ms = 20000;
  // Receive-path loss: a gradient or flux message from `sender` at iteration k is dropped at
  // `receiver` iff hash(loss_seed, receiver, sender, k, channel) < loss_probability.
  double loss_probability = 0.0;
  uint64_t loss_seed = 0;

  bool IsValid(std::string* error) const;
};

}  // namespace pevsched
