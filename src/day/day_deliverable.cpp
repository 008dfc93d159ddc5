#include "day/day_deliverable.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <utility>
#include <variant>

#include "centralised/qp_model.hpp"
#include "day/day_kpis.hpp"
#include "charging/state/charging.hpp"
#include "charging/model/scenario_clock.hpp"

namespace pevsched {

double RequestedInWindowKwh(const Session& session, const StationSpec& spec, int64_t k0) {
  if (session.arrival_slot >= k0) return session.energy_kwh;
  const double slots = static_cast<double>(std::max<int64_t>(session.departure_slot - k0, 0));
  return std::min(session.energy_kwh, spec.eta * kSlotHours * SessionPowerLimitKw(session, spec) * slots);
}

WindowLp BuildWindowLp(const FleetInputs& in, const DayProblem& day) {
  WindowLp lp;
  const int T = day.problem.slots;
  const int64_t k0 = day.first_slot, end = k0 + T;  // end = k1 + 1
  lp.slot_h = kSlotHours;
  lp.cap_kw = day.problem.b.cwiseMax(0.0);
  for (size_t a = 0; a < day.session_of_agent.size(); ++a) {
    const int j = day.session_of_agent[a];
    const Session& s = in.sessions[j];
    const StationSpec& spec = in.config.station_specs[s.station];
    const auto& cost = std::get<PevStationCost>(day.problem.costs[a]);
    const EnergyTarget& target = cost.targets.front();  // the day problem: one target per session
    WindowSession w;
    w.session = j;
    w.from_slot = target.from_slot;
    w.to_slot = target.to_slot;
    w.departure_slot = s.departure_slot;
    w.p_max_kw = target.p_max_kw;
    w.eta = cost.eta;
    w.departed = s.departure_slot <= end;
    w.arrived_before_window = s.arrival_slot < k0;
    w.energy_kwh = w.departed ? RequestedInWindowKwh(s, spec, k0) : target.energy_kwh;
    lp.sessions.push_back(w);
  }
  return lp;
}

namespace {

// One variable per (session, slot of its window) that can carry power; a session with nothing
// to receive has none (its row would leave no interior for Ipopt). Returns the variable count.
int AddWindowVariables(const WindowLp& lp, const std::vector<double>& weight_per_kwh_drawn, QpModel* model) {
  const int m = static_cast<int>(lp.sessions.size()), T = lp.slots();
  model->agents = m;
  model->slots = T;
  model->x_index.assign(static_cast<size_t>(m) * T, -1);
  std::vector<double> upper, linear;
  for (int j = 0; j < m; ++j) {
    const WindowSession& w = lp.sessions[j];
    if (!(w.energy_kwh > 0.0) || !(w.p_max_kw > 0.0)) continue;
    for (int t = std::max(w.from_slot, 0); t < std::min(w.to_slot, T); ++t) {
      const double u = std::min(w.p_max_kw, lp.cap_kw[t]);
      if (!(u > 0.0)) continue;
      model->x_index[static_cast<size_t>(j) * T + t] = static_cast<int>(upper.size());
      upper.push_back(u);
      linear.push_back(-weight_per_kwh_drawn[j] * lp.slot_h);  // Ipopt minimises
    }
  }
  const int n = static_cast<int>(upper.size());
  model->num_x = n;
  model->hessian_diag = Eigen::VectorXd::Zero(n);
  model->linear = Eigen::Map<const Eigen::VectorXd>(linear.data(), n);
  model->var_lower = Eigen::VectorXd::Zero(n);
  model->var_upper = Eigen::Map<const Eigen::VectorXd>(upper.data(), n);
  return n;
}

// Rows "sum over `vars` of coefficient * x <= rhs", one per call that has any variable.
struct RowAdder {
  QpModel* model;
  std::vector<double> row_upper;

  void Add(double rhs, const std::vector<std::pair<int, double>>& vars) {
    if (vars.empty()) return;
    model->row_start.push_back(static_cast<int>(model->triplets.size()));
    row_upper.push_back(rhs);
    for (const auto& [v, a] : vars) model->triplets.emplace_back(static_cast<int>(row_upper.size()) - 1, v, a);
  }
  void Finish() {
    model->row_start.push_back(static_cast<int>(model->triplets.size()));
    model->row_upper = Eigen::Map<const Eigen::VectorXd>(row_upper.data(), static_cast<int>(row_upper.size()));
    model->row_lower = Eigen::VectorXd::Constant(model->row_upper.size(), -std::numeric_limits<double>::infinity());
  }
};

// The feeder, sum_j x_j(t) <= cap(t), then each session's energy, eta_j slot_h sum_t x_j(t) <= E'_j.
void AddWindowRows(const WindowLp& lp, QpModel* model) {
  const int m = static_cast<int>(lp.sessions.size()), T = lp.slots();
  RowAdder rows{model, {}};
  for (int t = 0; t < T; ++t) {
    std::vector<std::pair<int, double>> vars;
    for (int j = 0; j < m; ++j)
      if (const int v = model->XIndex(j, t); v >= 0) vars.emplace_back(v, 1.0);
    rows.Add(lp.cap_kw[t], vars);
  }
  for (int j = 0; j < m; ++j) {
    const WindowSession& w = lp.sessions[j];
    std::vector<std::pair<int, double>> vars;
    for (int t = 0; t < T; ++t)
      if (const int v = model->XIndex(j, t); v >= 0) vars.emplace_back(v, w.eta * lp.slot_h);
    rows.Add(w.energy_kwh, vars);
  }
  rows.Finish();
}

}  // namespace

WindowLpSolution SolveWindowLp(const WindowLp& lp, const std::vector<double>& weight_per_kwh_drawn,
                               const IpoptOptions& options) {
  const int m = static_cast<int>(lp.sessions.size()), T = lp.slots();
  WindowLpSolution out;
  out.delivered_kwh.assign(m, 0.0);
  out.x_kw = Eigen::MatrixXd::Zero(m, T);
  if (static_cast<int>(weight_per_kwh_drawn.size()) != m) {
    out.status = IpoptStatus::kInvalidProblem;
    out.message = "one weight per session";
    return out;
  }
  QpModel model;
  const int n = AddWindowVariables(lp, weight_per_kwh_drawn, &model);
  if (n == 0) {  // nothing can be delivered
    out.status = IpoptStatus::kSolved;
    return out;
  }
  AddWindowRows(lp, &model);
  const QpSolution sol = SolveQp(model, options);
  out.status = sol.status;
  out.message = sol.message;
  out.solve_s = sol.solve_s;
  if (sol.y.size() != n) return out;
  for (int j = 0; j < m; ++j)
    for (int t = 0; t < T; ++t)
      if (const int v = model.XIndex(j, t); v >= 0) {
        // Interior-point iterates sit a hair inside the bounds; clip to the box.
        out.x_kw(j, t) = std::clamp(sol.y[v], 0.0, model.var_upper[v]);
        out.delivered_kwh[j] += lp.sessions[j].eta * lp.slot_h * out.x_kw(j, t);
      }
  return out;
}

std::vector<double> LeaveFirstWeights(const WindowLp& lp) {
  const int m = static_cast<int>(lp.sessions.size());
  std::vector<int> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const WindowSession &x = lp.sessions[a], &y = lp.sessions[b];
    if (x.departure_slot != y.departure_slot) return x.departure_slot < y.departure_slot;
    if (x.energy_kwh != y.energy_kwh) return x.energy_kwh < y.energy_kwh;
    return a < b;
  });
  std::vector<double> omega(m);
  for (int r = 0; r < m; ++r) omega[order[r]] = 1.0 + static_cast<double>(m - r) / m;
  return omega;
}

DayDeliverable ComputeDayDeliverable(const WindowLp& lp, const IpoptOptions& options) {
  DayDeliverable d;
  std::vector<double> stored(lp.sessions.size());
  for (size_t j = 0; j < lp.sessions.size(); ++j) stored[j] = lp.sessions[j].eta;
  d.max_lp = SolveWindowLp(lp, stored, options);
  for (double e : d.max_lp.delivered_kwh) d.max_deliverable_kwh += e;
  d.servable_lp = SolveWindowLp(lp, LeaveFirstWeights(lp), options);
  for (size_t j = 0; j < lp.sessions.size(); ++j) {
    const WindowSession& w = lp.sessions[j];
    d.sessions_arrived_before_window += w.arrived_before_window ? 1 : 0;
    if (!w.departed) continue;
    ++d.sessions_departed;
    const double got = d.servable_lp.delivered_kwh[j];
    d.max_deliverable_departed_kwh += got;
    if (w.energy_kwh - got <= FullyServedToleranceKwh(w.energy_kwh)) ++d.sessions_fully_servable;
  }
  d.sessions_fully_servable_share =
      d.sessions_departed > 0 ? static_cast<double>(d.sessions_fully_servable) / d.sessions_departed : 1.0;
  return d;
}

}  // namespace pevsched
