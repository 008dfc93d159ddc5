#include "gap/gap_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include <fmt/format.h>

#include "core/problem/agent_cost.hpp"
#include "core/problem/optimality_gap.hpp"
#include "protocol/problem_messages.hpp"
#include "protocol/active_slots.hpp"

namespace pevsched {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr size_t kReorderIterations = 256;

struct Shape {
  int n = 0;  // stations; agent n is the grid agent
  int slots = 0;
};

Shape FindShape(const HorizonLog& hl) {
  Shape s;
  if (hl.announcement) return {hl.announcement->stations, hl.announcement->slots};
  // No announcement: the grid agent is the highest sender heard.
  for (const auto& [id, p] : hl.problems) s = {std::max(s.n, id), p.slots};
  s.n = std::max(s.n, hl.max_gradient_sender);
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
  if (const auto it = hl.finish_decisions.find(grid); it != hl.finish_decisions.end()) {
    const FinishDecision& d = it->second;
    out->criterion = d.criterion;
    out->termination_iteration = d.finished == pev::gradient_t::FINISH_PREVIOUS ? d.iteration - 1 : d.iteration;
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

// One horizon's analysis, fed one iteration at a time in increasing order: it holds the
// agents' last known state (n + 1 by T), never the log's gradients.
class HorizonAnalysis {
 public:
  HorizonAnalysis(const HorizonLog& hl, const GapOptions& options);
  void AddIteration(int k, const std::map<int, GradientSample>& by);
  HorizonGap Finish(int64_t late_gradients);

 private:
  void SlotStats(int t);
  double AgentCost(int i) const {
    return CostValue(problem_.costs[i], x_.row(i).data(), problem_.ActiveRow(i), T_);
  }

  const HorizonLog& hl_;
  const GapOptions& options_;
  HorizonGap out_;
  Shape s_;
  int agents_ = 0, T_ = 0;
  Problem problem_;
  bool have_problem_ = false, dense_ = false;
  std::optional<double> f_star_;
  AgentMatrix x_, z_;  // last known state of every agent; before its first gradient, its x0
  std::map<int, std::vector<int>> active_;
  std::vector<double> f_;
  std::vector<int64_t> heard_in_;  // iterations with a gradient from the agent
  std::optional<AgentMatrix> x_at_end_;
  int bad_shape_ = 0;
  // Per-agent cost and per-slot balance and spread, recomputed only where a gradient moved
  // something: each iteration then costs O(n + T) plus what its messages carry, not O(n T),
  // so the time stays linear in the log. The sums run in the order TotalCost,
  // BalanceErrorAbs and GradientSpread use, so the figures are theirs to the bit.
  std::vector<double> cost_, slot_abs_, slot_spread_;
  std::vector<char> touched_;
  std::vector<int> touched_list_;
  double b_scale_ = 1.0;
};

HorizonAnalysis::HorizonAnalysis(const HorizonLog& hl, const GapOptions& options) : hl_(hl), options_(options) {
  out_.horizon_id = hl.horizon_id;
  s_ = FindShape(hl);
  agents_ = s_.n + 1;
  T_ = s_.slots;
  out_.agents = agents_;
  out_.slots = T_;
  if (!hl.announcement) out_.warnings.push_back("no horizon_t announcement in the log");

  std::string why;
  have_problem_ = RebuildProblem(hl, agents_, &problem_, &why);
  if (!have_problem_)
    out_.warnings.push_back("problem not rebuilt (" + why + "): f_recomputed, balance and spread are null");
  f_star_ = hl.benchmark ? std::optional<double>(hl.benchmark->f_star) : std::nullopt;
  if (!f_star_) {
    out_.complete = false;
    out_.warnings.push_back("no benchmark_t in the log: f_star is null");
  }
  out_.f_star = f_star_;
  FindTermination(hl, s_.n, &out_);

  // Dense agents x T state only when the log itself holds that much data (every agent's
  // problem, or a benchmark, plan or full set of allocations of this shape): a few small
  // messages claiming a large n or T then cannot make the analysis allocate n x T.
  dense_ = have_problem_ ||
           (hl.benchmark && hl.benchmark->agents == agents_ && hl.benchmark->slots == T_) ||
           (hl.plan && hl.plan->stations == s_.n && hl.plan->slots == T_) ||
           std::count_if(hl.allocations.begin(), hl.allocations.end(),
                         [&](const auto& a) { return a.second.slots == T_; }) == agents_;
  if (dense_) {
    x_ = AgentMatrix::Zero(agents_, T_);
    z_ = AgentMatrix::Zero(agents_, T_);
  }
  // Gradients are lean (the sender's active slots only, msgs/gradient_t.lcm): their slots come
  // from the sender's agent_problem_t.
  for (const auto& [id, p] : hl.problems)
    if (id >= 0 && id < agents_ && static_cast<int>(p.x0.size()) == T_ && static_cast<int>(p.active.size()) == T_) {
      active_[id] = ActiveSlotList(p.active.data(), T_);
      if (dense_)
        for (int t = 0; t < T_; ++t) x_(id, t) = p.x0[t];
    }
  if (const auto it = active_.find(options.station); it != active_.end()) out_.station_slots = it->second;
  for (const auto& [id, slots] : active_)
    if (id < s_.n && !slots.empty()) out_.active_stations.push_back(id);
  f_.assign(agents_, 0.0);
  heard_in_.assign(agents_, 0);
  b_scale_ = have_problem_ && T_ > 0 ? std::max(problem_.b.cwiseAbs().maxCoeff(), 1.0) : 1.0;
  if (have_problem_) {
    cost_.resize(agents_);
    for (int i = 0; i < agents_; ++i) cost_[i] = AgentCost(i);
    slot_abs_.resize(T_);
    slot_spread_.resize(T_);
    touched_.assign(T_, 0);
    for (int t = 0; t < T_; ++t) SlotStats(t);
  }
}

void HorizonAnalysis::SlotStats(int t) {
  double sum = -problem_.b[t], hi = -std::numeric_limits<double>::infinity(),
         lo = std::numeric_limits<double>::infinity();
  for (int i = 0; i < agents_; ++i) {
    if (!problem_.IsActive(i, t)) continue;
    sum += problem_.a[i] * x_(i, t);
    hi = std::max(hi, z_(i, t));
    lo = std::min(lo, z_(i, t));
  }
  slot_abs_[t] = std::fabs(sum);
  slot_spread_[t] = hi >= lo ? hi - lo : 0.0;
}

void HorizonAnalysis::AddIteration(int k, const std::map<int, GradientSample>& by) {
  GapRow row;
  row.iteration = k;
  for (const auto& [id, g] : by) {
    if (id >= 0 && id < agents_) ++heard_in_[id];
    const auto slots = active_.find(id);
    if (id < 0 || id >= agents_ || slots == active_.end() || g.x.size() != slots->second.size() ||
        g.z.size() != slots->second.size()) {
      ++bad_shape_;
      continue;
    }
    ++row.agents_heard;
    if (id == options_.station) row.station_x = g.x;
    f_[id] = g.f;
    if (!dense_) continue;
    for (size_t c = 0; c < slots->second.size(); ++c) {
      const int t = slots->second[c];
      x_(id, t) = g.x[c];
      z_(id, t) = g.z[c];
      if (have_problem_ && !touched_[t]) {
        touched_[t] = 1;
        touched_list_.push_back(t);
      }
    }
    if (have_problem_) cost_[id] = AgentCost(id);
  }
  row.stale_agents = agents_ - row.agents_heard;
  for (double fi : f_) row.f += fi;
  if (have_problem_) {
    for (int t : touched_list_) {
      SlotStats(t);
      touched_[t] = 0;
    }
    touched_list_.clear();
    double total = 0.0, worst = 0.0, spread = 0.0;
    for (double c : cost_) total += c;
    for (int t = 0; t < T_; ++t) {
      worst = std::max(worst, slot_abs_[t]);
      spread = std::max(spread, slot_spread_[t]);
    }
    row.f_recomputed = total;
    row.balance_error = worst / b_scale_;
    row.spread = spread;
  } else {
    row.f_recomputed = row.balance_error = row.spread = kNaN;
  }
  row.f_star = f_star_.value_or(kNaN);
  row.residual = row.f - row.f_star;
  row.relative_gap = RelativeGap(row.f, row.f_star);
  if (have_problem_ && row.stale_agents == 0)
    out_.f_mismatch_max = std::max(out_.f_mismatch_max, std::fabs(row.f - row.f_recomputed));
  if (dense_ && out_.termination_iteration && k == *out_.termination_iteration) x_at_end_ = x_;
  out_.rows.push_back(std::move(row));
}

HorizonGap HorizonAnalysis::Finish(int64_t late_gradients) {
  HorizonGap& out = out_;
  std::set<int> missing;
  for (int i = 0; i < agents_; ++i)
    if (heard_in_[i] < static_cast<int64_t>(out.rows.size())) missing.insert(i);
  if (bad_shape_ > 0) out.warnings.push_back(fmt::format("{} gradient_t of the wrong shape ignored", bad_shape_));
  if (late_gradients > 0)
    out.warnings.push_back(fmt::format("{} gradient_t more than {} iterations late in the log ignored", late_gradients,
                                       kReorderIterations));
  if (!out.rows.empty() && out.f_mismatch_max > 1e-6 * std::max(1.0, std::fabs(out.rows.back().f)))
    out.warnings.push_back(fmt::format("sum of reported f and F(x) recomputed disagree by {:.3g}", out.f_mismatch_max));
  out.missing_agents.assign(missing.begin(), missing.end());
  if (!missing.empty()) {
    out.complete = false;
    out.warnings.push_back(fmt::format("{} agent(s) missing from some iteration; their last known x is used",
                                       missing.size()));
  }

  AgentMatrix xf = dense_ ? AgentMatrix::Zero(agents_, T_) : AgentMatrix();
  if (!dense_) {
    if (!out.rows.empty()) out.final_source = "gradient";
  } else if (!FinalFromMessages(hl_, s_, &xf, &out)) {
    if (x_at_end_) {
      xf = *x_at_end_;
      out.final_source = "gradient";
    } else if (!out.rows.empty()) {
      xf = x_;
      out.final_source = "gradient";
    }
    if (!out.final_source.empty())
      out.warnings.push_back("no plan_t or allocations; the final x is the last gradients' x");
  }
  if (!out.final_source.empty()) {
    if (have_problem_) {
      out.f_final = TotalCost(problem_, xf);
      out.balance_error_final = BalanceErrorRel(problem_, xf);
    }
    if (f_star_ && out.f_final) out.relative_gap_final = RelativeGap(*out.f_final, *f_star_);
    const auto& b = hl_.benchmark;
    if (dense_ && b && static_cast<int>(b->x_star.size()) == agents_ && b->slots == T_)
      out.x_gap_inf_kw = XGapInf(xf, b->x_star);
  }
  if (options_.dt && options_.max_degree && have_problem_)
    out.epsilon_bound = EpsilonBound(*options_.dt, problem_.a.minCoeff(), *options_.max_degree);
  else
    out.warnings.push_back("epsilon_bound needs --dt, --max-degree and the rebuilt problem");
  return std::move(out_);
}

// Puts each horizon's gradients in iteration order for its HorizonAnalysis. Agents run
// asynchronously, so iteration k's gradients reach the log interleaved with later ones: the
// last kReorderIterations iterations are held open (the last copy of a repeated gradient
// wins), and a gradient for an iteration already analysed is counted late and ignored.
class IterationOrder : public GradientSink {
 public:
  IterationOrder(const CollectedLog& log, const GapOptions& options) {
    for (const auto& [id, hl] : log.horizons) streams_.emplace(id, std::make_unique<Stream>(hl, options));
  }
  void Gradient(int64_t horizon_id, int iteration, int sender, GradientSample&& sample) override {
    const auto it = streams_.find(horizon_id);
    if (it == streams_.end()) return;  // the first pass saw every horizon; a changed file
    Stream& st = *it->second;
    if (st.analysed_up_to && iteration <= *st.analysed_up_to) {
      ++st.late;
      return;
    }
    st.open[iteration][sender] = std::move(sample);
    if (st.open.size() > kReorderIterations) st.AnalyseOldest();
  }
  GapReport Finish() {
    GapReport r;
    for (auto& [id, st] : streams_) {
      while (!st->open.empty()) st->AnalyseOldest();
      r.horizons.push_back(st->analysis.Finish(st->late));
    }
    return r;
  }

 private:
  struct Stream {
    Stream(const HorizonLog& hl, const GapOptions& options) : analysis(hl, options) {}
    void AnalyseOldest() {
      const auto oldest = open.begin();
      analysis.AddIteration(oldest->first, oldest->second);
      analysed_up_to = oldest->first;
      open.erase(oldest);
    }
    HorizonAnalysis analysis;
    std::map<int, std::map<int, GradientSample>> open;  // iteration -> sender -> sample
    std::optional<int> analysed_up_to;
    int64_t late = 0;
  };
  std::map<int64_t, std::unique_ptr<Stream>> streams_;
};

}  // namespace

bool GapReport::complete() const {
  if (log_damaged || horizons.empty()) return false;
  return std::all_of(horizons.begin(), horizons.end(), [](const HorizonGap& h) { return h.complete; });
}

bool AnalyseLog(const std::string& path, const CollectedLog& log, const GapOptions& options,
                const GapLimits& limits, GapReport* report, std::string* error) {
  IterationOrder order(log, options);
  if (!StreamGradients(path, limits, &order, error)) return false;
  GapReport& r = *report;
  r = order.Finish();
  r.log_damaged = log.damaged;
  r.damage = log.damage;
  r.damage_count = log.damage_count;
  r.skipped_bytes = log.skipped_bytes;
  r.events = log.events;
  r.undecodable = log.undecodable;
  r.file_bytes = log.file_bytes;
  return true;
}

}  // namespace pevsched
