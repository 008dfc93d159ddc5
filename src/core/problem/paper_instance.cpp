#include "core/problem/paper_instance.hpp"

#include "core/noise/counter_rng.hpp"

namespace pevsched {

bool QuadraticBoxInstanceOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (agents < 1) return fail("agents must be >= 1");
  if (slots < 1) return fail("slots must be >= 1");
  if (b.size() != 1 && b.size() != static_cast<size_t>(slots))
    return fail("b must be one number or one per slot");
  if (!(a.lo > 0.0 && a.lo <= a.hi)) return fail("a: need 0 < min <= max");
  if (!(g.lo >= 0.0 && g.lo <= g.hi && g.hi > 0.0)) return fail("g: need 0 <= min <= max, max > 0");
  if (!(c.lo <= c.hi)) return fail("c: need min <= max");
  if (!(x_min <= x_max)) return fail("x_min must be <= x_max");
  if (!(penalty.weight >= 0.0)) return fail("penalty weight must be >= 0");
  return true;
}

Problem MakeQuadraticBoxInstance(const QuadraticBoxInstanceOptions& o) {
  Problem p;
  p.slots = o.slots;
  p.a.resize(o.agents);
  p.b.resize(o.slots);
  for (int t = 0; t < o.slots; ++t) p.b[t] = o.b.size() == 1 ? o.b[0] : o.b[t];
  auto unit = [&](int agent, int which) {
    return ToOpenUnit(HashCounter(o.seed, static_cast<uint64_t>(agent), which, 0x1a57, 0, 0));
  };
  p.costs.reserve(o.agents);
  for (int i = 0; i < o.agents; ++i) {
    p.a[i] = o.a.Draw(unit(i, 0));
    QuadraticBoxCost cost;
    cost.g = o.g.Draw(unit(i, 1));
    cost.c = o.c.Draw(unit(i, 2));
    cost.x_min = o.x_min;
    cost.x_max = o.x_max;
    cost.penalty = o.penalty;
    p.costs.emplace_back(cost);
  }
  return p;
}

}  // namespace pevsched
