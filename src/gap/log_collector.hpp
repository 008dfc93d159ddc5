#pragma once
// pev-gap reads a log in two passes, so that its memory does not grow with the log. The first
// (CollectLog) keeps every fleet message but the gradients, grouped by horizon, and of the
// gradients only what sizes the analysis (the highest sender, the termination decisions). The
// second (StreamGradients) hands each gradient to a sink as it is read. Messages are recognised
// by their type fingerprint, not their channel, so a log recorded under another channel prefix
// reads the same.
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

#include "protocol/message_limits.hpp"

namespace pevsched {

// What pev-gap needs of one gradient_t.
struct GradientSample {
  std::vector<double> x, z;
  double f = 0.0;
  int8_t finished = 0;
  std::string criterion;
};

// A gradient whose sender declared the end (finished != GOING_ON), the earliest per sender.
struct FinishDecision {
  int iteration = 0;
  int8_t finished = 0;
  std::string criterion;
};

struct HorizonLog {
  int64_t horizon_id = 0;
  std::optional<pev::horizon_t> announcement;  // the start = 1 one if it was recorded
  std::map<int, pev::agent_problem_t> problems;  // by sender
  int max_gradient_sender = -1;               // the highest sender of a gradient_t
  std::map<int, FinishDecision> finish_decisions;  // by sender
  std::optional<pev::benchmark_t> benchmark;
  std::optional<pev::plan_t> plan;  // the last one that is not PENDING (else the last one)
  std::map<int, pev::allocation_t> allocations;  // by sender
};

// What pev-gap accepts at all (--max-agents, --max-slots; docs/gap.md): the protocol's message
// limits, with pev-gap's own defaults.
struct GapLimits : MessageLimits {
  GapLimits() : MessageLimits{1000, 1000} {}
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

// The second pass: every gradient_t that decodes and is within the limits, in log order.
class GradientSink {
 public:
  virtual ~GradientSink() = default;
  virtual void Gradient(int64_t horizon_id, int iteration, int sender, GradientSample&& sample) = 0;
};
bool StreamGradients(const std::string& path, const GapLimits& limits, GradientSink* sink, std::string* error);

}  // namespace pevsched
