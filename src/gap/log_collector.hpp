#pragma once
// pev-gap's first pass: every fleet message of an LCM event log, grouped by horizon. Messages
// are recognised by their type fingerprint, not their channel, so a log recorded under another
// channel prefix reads the same.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pev/agent_problem_t.hpp"
#include "pev/allocation_t.hpp"
#include "pev/benchmark_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"

namespace pevsched {

// What pev-gap needs of one gradient_t (echoes are dropped to keep the memory small).
struct GradientSample {
  std::vector<double> x, z;
  double f = 0.0;
  int8_t finished = 0;
  std::string criterion;
};

struct HorizonLog {
  int64_t horizon_id = 0;
  std::optional<pev::horizon_t> announcement;  // the start = 1 one if it was recorded
  std::map<int, pev::agent_problem_t> problems;  // by sender
  std::map<int, std::map<int, GradientSample>> gradients;  // iteration -> sender -> sample
  std::optional<pev::benchmark_t> benchmark;
  std::optional<pev::plan_t> plan;  // the last one that is not PENDING (else the last one)
  std::map<int, pev::allocation_t> allocations;  // by sender
};

// What pev-gap accepts at all (--max-agents, --max-slots): messages whose own sizes or sender
// exceed these are rejected and counted before anything is stored or sized from them, so no
// message's claim can make the analysis allocate or loop beyond these bounds.
struct GapLimits {
  int max_agents = 1000;  // n + 1: stations and the grid agent
  int max_slots = 1000;   // T
};

struct CollectedLog {
  std::map<int64_t, HorizonLog> horizons;
  bool damaged = false;
  std::string damage;  // the reader's description of the first damage
  int64_t damage_count = 0;
  int64_t skipped_bytes = 0;
  int64_t events = 0;
  int64_t undecodable = 0;  // events with a fleet fingerprint that did not decode
  int64_t foreign = 0;      // events of other types
  int64_t rejected = 0;     // decoded, but a sender or size beyond GapLimits (or negative)
  int64_t oversized = 0;    // events above the reader's payload limit, skipped unread
  int64_t file_bytes = 0;
};

// False (with *error) only if the file cannot be opened; damage is read past (resync).
bool CollectLog(const std::string& path, CollectedLog* out, std::string* error,
                const GapLimits& limits = {});

}  // namespace pevsched
