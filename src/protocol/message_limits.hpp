#pragma once
// The one set of limits on what a message may claim about its own size: its sender, its n and
// its T, with the defaults of config/limits.hpp. An offline reader that knows no horizon yet
// (pev-gap, with --max-agents/--max-slots) judges each message by these before anything is
// stored or sized from it, so no claim can make it allocate or loop beyond them. A live
// receiver knows its horizon and judges more strictly (HeaderFilter in message_checks.hpp).
#include <cstdint>

#include "config/limits.hpp"
#include "pev/agent_problem_t.hpp"
#include "pev/allocation_t.hpp"
#include "pev/benchmark_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"

namespace pevsched {

struct MessageLimits {
  int max_agents = limits::kMaxStations + 1;  // n + 1: stations and the grid agent
  int max_slots = limits::kMaxHorizonSlots;  // T
};

// Each message's own claims (sender, n, T) within the limits; the benchmark's sender is -2 and
// is not judged here. Iterations count from 0: a negative one is no fleet's.
bool WithinLimits(const pev::gradient_t& m, const MessageLimits& l);
bool WithinLimits(const pev::horizon_t& m, const MessageLimits& l);
bool WithinLimits(const pev::agent_problem_t& m, const MessageLimits& l);
bool WithinLimits(const pev::benchmark_t& m, const MessageLimits& l);
bool WithinLimits(const pev::plan_t& m, const MessageLimits& l);
bool WithinLimits(const pev::allocation_t& m, const MessageLimits& l);

}  // namespace pevsched
