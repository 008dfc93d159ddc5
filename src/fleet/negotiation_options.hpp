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
  // The grid agent is held to a longer limit by the stations: losing it costs the whole horizon
  // (exit 5), waiting for it only time. While it runs at all, however starved, it is never
  // silent that long: it sends a heartbeat (its newest gradient again, carrying its iteration)
  // every heartbeat_ms it spends waiting. So only a grid that got no CPU at all for this long
  // of a station's own listening (stopped, or dead) is given up on.
  int grid_dead_after_ms = 15000;
  int heartbeat_ms = 250;
  int startup_timeout_ms = 20000;
  // While it waits, an agent repeats its latest messages after a delay learnt from recent
  // round times (RepeatDelay), never sooner than this, never later than a quarter round timeout.
  int repeat_floor_ms = 5;
  // A poll that returns this much later than asked means this process was stopped or starved:
  // it was not listening, so its silence clocks restart (nobody is judged silent for it).
  int stall_ms = 250;
  // Receive-path loss: the c-th copy of a gradient or flux message from `sender` at iteration
  // k to reach `receiver` is dropped iff hash(loss_seed, receiver, sender, k, channel, c) <
  // loss_probability: every delivery draws anew, so a repeat can beat it.
  double loss_probability = 0.0;
  uint64_t loss_seed = 0;

  bool IsValid(std::string* error) const;
};

}  // namespace pevsched
