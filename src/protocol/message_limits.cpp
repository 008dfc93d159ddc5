#include "protocol/message_limits.hpp"

namespace pevsched {
namespace {

bool Sender(int32_t id, const MessageLimits& l) { return id >= 0 && id < l.max_agents; }
bool Slots(int32_t t, const MessageLimits& l) { return t >= 0 && t <= l.max_slots; }

}  // namespace

bool WithinLimits(const pev::gradient_t& m, const MessageLimits& l) {
  // k - 1 of an INT32_MIN iteration would overflow.
  return Sender(m.header.sender_id, l) && Slots(m.slots, l) && m.num_active <= m.slots &&
         m.header.iteration >= 0;
}
bool WithinLimits(const pev::horizon_t& m, const MessageLimits& l) {
  return Slots(m.slots, l) && m.stations >= 0 && m.stations < l.max_agents;
}
bool WithinLimits(const pev::agent_problem_t& m, const MessageLimits& l) {
  return Sender(m.header.sender_id, l) && Slots(m.slots, l);
}
bool WithinLimits(const pev::benchmark_t& m, const MessageLimits& l) {
  return Slots(m.slots, l) && m.agents >= 0 && m.agents <= l.max_agents;
}
bool WithinLimits(const pev::plan_t& m, const MessageLimits& l) {
  return Slots(m.slots, l) && m.stations >= 0 && m.stations < l.max_agents;
}
bool WithinLimits(const pev::allocation_t& m, const MessageLimits& l) {
  return Sender(m.header.sender_id, l) && Slots(m.slots, l);
}

}  // namespace pevsched
