#include "gap/gap_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/problem/agent_cost.hpp"
#include "core/problem/optimality_gap.hpp"
#include "fleet/problem_messages.hpp"
#include "transport/active_slots.hpp"

namespace pevsched {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Shape {
  int n = 0;  // stations; agent n is the grid agent
  int slots = 0;
};

Shape FindShape(const HorizonLog& hl) {
  Shape s;
  if (hl.announcement) return {hl.announcement->stations, hl.announcement->slots};
  // No announcement: the grid agent is the highest sender heard.
  for (const auto& [id, p] : hl.problems) s = {std::max(s.n, id), p.slots};
  for (const auto& [k, by] : hl.gradients)
    for (const auto& [id, g] : by) s.n = std::max(s.n, id);
  return s;
}

bool RebuildProblem(const HorizonLog& hl, int agents, Problem* problem, std::string* why) {
  if (!hl.announcement) {
    *why = "no horizon_t announcement";
    return false;
  }
  std::vector<pev::agent_problem_t> msgs;
  for (int i = 0; i < agents; ++i) {
    const auto it = hl.problems.find(i);
    if (it == hl.problems.end()) {
      *why = fmt::format("no agent_problem_t from agent {}", i);
      return false;
    }
    msgs.push_back(it->second);
  }
  return ProblemFromMessages(msgs, hl.announcement->available_kw, problem, why);
}

// The grid agent's decision: FINISH_PREVIOUS means x(k-1) is the result.
void FindTermination(const HorizonLog& hl, int grid, HorizonGap* out) {
  for (const auto& [k, by] : hl.gradients) {
    const auto it = by.find(grid);
    if (it == by.end() || it->second.finished == pev::gradient_t::GOING_ON) continue;
    out->criterion = it->second.criterion;
    out->termination_iteration = it->second.finished == pev::gradient_t::FINISH_PREVIOUS ? k - 1 : k;
    out->termination_source = "gradient";
    return;
  }
  if (const auto it = hl.allocations.find(grid); it != hl.allocations.end()) {
    out->criterion = it->second.termination;
    out->termination_iteration = it->second.iterations;
    out->termination_source = "allocation";
    out->warnings.push_back("the grid's final gradient is missing; termination from its allocation");
    return;
  }
  out->complete = false;
  out->warnings.push_back("no termination decision in the log (grid gradient or allocation)");
}

// The result: the plan, else every agent's allocation, else the x known at termination.
bool FinalFromMessages(const HorizonLog& hl, const Shape& s, AgentMatrix* x, HorizonGap* out) {
  const int T = s.slots;
  if (hl.plan && hl.plan->stations == s.n && hl.plan->slots == T &&
      hl.plan->committed != pev::plan_t::PENDING) {
    for (int i = 0; i < s.n; ++i)
      for (int t = 0; t < T; ++t) (*x)(i, t) = hl.plan->x[i][t];
    for (int t = 0; t < T; ++t) (*x)(s.n, t) = hl.plan->s[t];
    out->final_source = "plan";
    out->projection_kw = hl.plan->projection_kw;
    out->projection_total_kw = hl.plan->projection_total_kw;
    if (hl.plan->committed != pev::plan_t::COMMITTED)
      out->warnings.push_back("the plan was not committed: " + hl.plan->reason);
    return true;
  }
  if (static_cast<int>(hl.allocations.size()) == s.n + 1) {
    for (const auto& [id, a] : hl.allocations) {
      if (id < 0 || id > s.n || a.slots != T) return false;
      for (int t = 0; t < T; ++t) (*x)(id, t) = a.x[t];
    }
    out->final_source = "allocation";
    out->warnings.push_back("no decided plan_t; the final x is the agents' allocations");
    return true;
  }
  return false;
}

}  // namespace

HorizonGap AnalyseHorizon(const HorizonLog& hl, const GapOptions& options) {
  HorizonGap out;
  out.horizon_id = hl.horizon_id;
  const Shape s = FindShape(hl);
  const int agents = s.n + 1, T = s.slots;
  out.agents = agents;
  out.slots = T;
  if (!hl.announcement) out.warnings.push_back("no horizon_t announcement in the log");

  Problem problem;
  std::string why;
  const bool have_problem = RebuildProblem(hl, agents, &problem, &why);
  if (!have_problem)
    out.warnings.push_back("problem not rebuilt (" + why + "): f_recomputed, balance and spread are null");
  const std::optional<double> f_star =
      hl.benchmark ? std::optional<double>(hl.benchmark->f_star) : std::nullopt;
  if (!f_star) {
    out.complete = false;
    out.warnings.push_back("no benchmark_t in the log: f_star is null");
  }
  out.f_star = f_star;
  FindTermination(hl, s.n, &out);

  // Dense agents x T state only when the log itself holds that much data (every agent's
  // problem, or a benchmark, plan or full set of allocations of this shape): a few small
  // messages claiming a large n or T then cannot make the analysis allocate n x T.
  const bool dense = have_problem ||
                     (hl.benchmark && hl.benchmark->agents == agents && hl.benchmark->slots == T) ||
                     (hl.plan && hl.plan->stations == s.n && hl.plan->slots == T) ||
                     std::count_if(hl.allocations.begin(), hl.allocations.end(),
                                   [&](const auto& a) { return a.second.slots == T; }) == agents;
  // Last known state of every agent; before its first gradient, its x0.
  AgentMatrix x, z;
  if (dense) {
    x = AgentMatrix::Zero(agents, T);
    z = AgentMatrix::Zero(agents, T);
  }
  // Gradients are lean (the sender's active slots only, msgs/gradient_t.lcm): their slots come
  // from the sender's agent_problem_t.
  std::map<int, std::vector<int>> active;
  for (const auto& [id, p] : hl.problems)
    if (id >= 0 && id < agents && static_cast<int>(p.x0.size()) == T && static_cast<int>(p.active.size()) == T) {
      active[id] = ActiveSlotList(p.active.data(), T);
      if (dense)
        for (int t = 0; t < T; ++t) x(id, t) = p.x0[t];
    }
  if (const auto it = active.find(options.station); it != active.end()) out.station_slots = it->second;
  std::vector<double> f(agents, 0.0);
  std::vector<int64_t> heard_in(agents, 0);  // iterations with a gradient from the agent
  std::optional<AgentMatrix> x_at_end;
  int bad_shape = 0;

  // Per-agent cost and per-slot balance and spread, recomputed only where a gradient moved
  // something: each iteration then costs O(n + T) plus what its messages carry, not O(n T),
  // so the time stays linear in the log. The sums run in the order TotalCost,
  // BalanceErrorAbs and GradientSpread use, so the figures are theirs to the bit.
  std::vector<double> cost, slot_abs, slot_spread;
  std::vector<char> touched;
  std::vector<int> touched_list;
  auto slot_stats = [&](int t) {
    double sum = -problem.b[t], hi = -std::numeric_limits<double>::infinity(),
           lo = std::numeric_limits<double>::infinity();
    for (int i = 0; i < agents; ++i) {
      if (!problem.IsActive(i, t)) continue;
      sum += problem.a[i] * x(i, t);
      hi = std::max(hi, z(i, t));
      lo = std::min(lo, z(i, t));
    }
    slot_abs[t] = std::fabs(sum);
    slot_spread[t] = hi >= lo ? hi - lo : 0.0;
  };
  auto agent_cost = [&](int i) { return CostValue(problem.costs[i], x.row(i).data(), problem.ActiveRow(i), T); };
  const double b_scale = have_problem && T > 0 ? std::max(problem.b.cwiseAbs().maxCoeff(), 1.0) : 1.0;
  if (have_problem) {
    cost.resize(agents);
    for (int i = 0; i < agents; ++i) cost[i] = agent_cost(i);
    slot_abs.resize(T);
    slot_spread.resize(T);
    touched.assign(T, 0);
    for (int t = 0; t < T; ++t) slot_stats(t);
  }

  for (const auto& [k, by] : hl.gradients) {
    GapRow row;
    row.iteration = k;
    for (const auto& [id, g] : by) {
      if (id >= 0 && id < agents) ++heard_in[id];
      const auto slots = active.find(id);
      if (id < 0 || id >= agents || slots == active.end() || g.x.size() != slots->second.size() ||
          g.z.size() != slots->second.size()) {
        ++bad_shape;
        continue;
      }
      ++row.agents_heard;
      if (id == options.station) row.station_x = g.x;
      f[id] = g.f;
      if (!dense) continue;
      for (size_t c = 0; c < slots->second.size(); ++c) {
        const int t = slots->second[c];
        x(id, t) = g.x[c];
        z(id, t) = g.z[c];
        if (have_problem && !touched[t]) {
          touched[t] = 1;
          touched_list.push_back(t);
        }
      }
      if (have_problem) cost[id] = agent_cost(id);
    }
    row.stale_agents = agents - row.agents_heard;
    for (double fi : f) row.f += fi;
    if (have_problem) {
      for (int t : touched_list) {
        slot_stats(t);
        touched[t] = 0;
      }
      touched_list.clear();
      double total = 0.0, worst = 0.0, spread = 0.0;
      for (double c : cost) total += c;
      for (int t = 0; t < T; ++t) {
        worst = std::max(worst, slot_abs[t]);
        spread = std::max(spread, slot_spread[t]);
      }
      row.f_recomputed = total;
      row.balance_error = worst / b_scale;
      row.spread = spread;
    } else {
      row.f_recomputed = row.balance_error = row.spread = kNaN;
    }
    row.f_star = f_star.value_or(kNaN);
    row.residual = row.f - row.f_star;
    row.relative_gap = RelativeGap(row.f, row.f_star);
    if (have_problem && row.stale_agents == 0)
      out.f_mismatch_max = std::max(out.f_mismatch_max, std::fabs(row.f - row.f_recomputed));
    if (dense && out.termination_iteration && k == *out.termination_iteration) x_at_end = x;
    out.rows.push_back(std::move(row));
  }
  std::set<int> missing;
  for (int i = 0; i < agents; ++i)
    if (heard_in[i] < static_cast<int64_t>(out.rows.size())) missing.insert(i);
  if (bad_shape > 0) out.warnings.push_back(fmt::format("{} gradient_t of the wrong shape ignored", bad_shape));
  if (!out.rows.empty() && out.f_mismatch_max > 1e-6 * std::max(1.0, std::fabs(out.rows.back().f)))
    out.warnings.push_back(fmt::format("sum of reported f and F(x) recomputed disagree by {:.3g}", out.f_mismatch_max));
  out.missing_agents.assign(missing.begin(), missing.end());
  if (!missing.empty()) {
    out.complete = false;
    out.warnings.push_back(fmt::format("{} agent(s) missing from some iteration; their last known x is used",
                                       missing.size()));
  }

  AgentMatrix xf = dense ? AgentMatrix::Zero(agents, T) : AgentMatrix();
  if (!dense) {
    if (!out.rows.empty()) out.final_source = "gradient";
  } else if (!FinalFromMessages(hl, s, &xf, &out)) {
    if (x_at_end) {
      xf = *x_at_end;
      out.final_source = "gradient";
    } else if (!out.rows.empty()) {
      xf = x;
      out.final_source = "gradient";
    }
    if (!out.final_source.empty())
      out.warnings.push_back("no plan_t or allocations; the final x is the last gradients' x");
  }
  if (!out.final_source.empty()) {
    if (have_problem) {
      out.f_final = TotalCost(problem, xf);
      out.balance_error_final = BalanceErrorRel(problem, xf);
    }
    if (f_star && out.f_final) out.relative_gap_final = RelativeGap(*out.f_final, *f_star);
    const auto& b = hl.benchmark;
    if (dense && b && static_cast<int>(b->x_star.size()) == agents && b->slots == T) out.x_gap_inf_kw = XGapInf(xf, b->x_star);
  }
  if (options.dt && options.max_degree && have_problem)
    out.epsilon_bound = EpsilonBound(*options.dt, problem.a.minCoeff(), *options.max_degree);
  else
    out.warnings.push_back("epsilon_bound needs --dt, --max-degree and the rebuilt problem");
  return out;
}

bool GapReport::complete() const {
  if (log_damaged || horizons.empty()) return false;
  return std::all_of(horizons.begin(), horizons.end(), [](const HorizonGap& h) { return h.complete; });
}

GapReport AnalyseLog(const CollectedLog& log, const GapOptions& options) {
  GapReport r;
  for (const auto& [id, hl] : log.horizons) r.horizons.push_back(AnalyseHorizon(hl, options));
  r.log_damaged = log.damaged;
  r.damage = log.damage;
  r.damage_count = log.damage_count;
  r.skipped_bytes = log.skipped_bytes;
  r.events = log.events;
  r.undecodable = log.undecodable;
  r.file_bytes = log.file_bytes;
  return r;
}

}  // namespace pevsched
