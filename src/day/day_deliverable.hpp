#pragma once
// The most a day could have delivered (docs/design.md §3.11; docs/day.md "Day summary keys"):
// LPs of the day window [k0, k1] with a HARD feeder cap, solved by Ipopt on a QpModel with a
// zero Hessian (centralised/ipopt_solver.hpp SolveQp). Pure: no files.
//
//   Variables  x_j(t) for every session j of the day and every slot t of its window W_j (the
//              slots in [k0, k1] it is plugged in), 0 <= x_j(t) <= p_max_j.
//   Feeder     sum_j x_j(t) <= max(P(t), 0) in every slot (P is a hard cap here, whatever the
//              grid mode; the day problem's capacity mode only penalises going over it).
//   Energy     eta_j * slot_h * sum_{t in W_j} x_j(t) <= E'_j (the window rule below).
//
// Window rule, per session j (E_j requested, a_j arrival, d_j departure exclusive):
//   - departed (d_j <= k1 + 1) and arrived in the window (a_j >= k0): E'_j = E_j;
//   - departed and arrived before k0: E'_j = min(E_j, eta_j * slot_h * p_max_j * (d_j - k0)),
//     what was deliverable from k0 on (what it got before k0 is not part of the day);
//   - still plugged in at k1 + 1: the day problem's target (day/day_problem.hpp), what it must
//     have by then to be served in full afterwards at p_max_j.
// The KPIs (day/day_kpis.hpp) count the departed sessions' requests by the same rule.
//
// max_deliverable: maximise sum_j eta_j * slot_h * sum_t x_j(t), the total stored energy.
//
// Servable (leave first): maximise sum_j omega_j * slot_h * sum_t x_j(t) (weights per kWh drawn)
// with omega_j = 1 + (M - r_j) / M, r_j = 0..M-1 the session's rank by (departure slot, E'_j,
// session index), the sessions still plugged in at k1 + 1 ranked by their departure too. So
// omega_j is strictly decreasing in the departure slot, and within a slot the smaller need
// comes first. The drawn energies y_j = slot_h * sum_t x_j(t) a schedule can reach form a
// polymatroid (flows from the feeder through the slots to the sessions), so for any positive,
// distinct weights the LP's optimum is the greedy one in weight order: the first session to
// leave gets the most it can, then the next as much as it can on top, and so on. It is unique,
// whatever the weights' spacing. The sessions it fills (within FullyServedToleranceKwh) are
// fully servable together: their share is a lower bound of the most sessions any schedule can
// fill (an integer problem), and the share a leave-first operator reaches.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "centralised/ipopt_solver.hpp"
#include "day/day_problem.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

struct WindowSession {
  int session = -1;           // index into the sessions (-1 in a hand-made instance)
  int from_slot = 0;          // W_j = [from_slot, to_slot), relative to k0
  int to_slot = 0;
  int64_t departure_slot = 0; // absolute, exclusive: the leave-first order
  double p_max_kw = 0.0;
  double eta = 1.0;
  double energy_kwh = 0.0;    // E'_j by the window rule
  bool departed = false;      // departure_slot <= k1 + 1
  bool arrived_before_window = false;
};

struct WindowLp {
  double slot_h = 0.25;
  Eigen::VectorXd cap_kw;     // per slot: max(P(t), 0)
  std::vector<WindowSession> sessions;
  int slots() const { return static_cast<int>(cap_kw.size()); }
};

// E'_j of a session that departed by k1 + 1 (the window rule above).
double RequestedInWindowKwh(const Session& session, const StationSpec& spec, int64_t k0);

// The day's sessions (those of the day problem, in its agent order) and P(t) of the day problem.
WindowLp BuildWindowLp(const FleetInputs& in, const DayProblem& day);

struct WindowLpSolution {
  std::vector<double> delivered_kwh;  // per WindowSession: eta_j * slot_h * sum_t x_j(t)
  Eigen::MatrixXd x_kw;               // sessions x slots, 0 outside the windows
  IpoptStatus status = IpoptStatus::kError;
  std::string message;
  double solve_s = 0.0;
  bool ok() const {
    return status == IpoptStatus::kSolved || status == IpoptStatus::kSolvedToAcceptableLevel;
  }
};

// maximise sum_j weight_per_kwh_drawn[j] * slot_h * sum_t x_j(t) under the constraints above.
WindowLpSolution SolveWindowLp(const WindowLp& lp, const std::vector<double>& weight_per_kwh_drawn,
                               const IpoptOptions& options);

// omega_j of the leave-first LP (see above).
std::vector<double> LeaveFirstWeights(const WindowLp& lp);

struct DayDeliverable {
  double max_deliverable_kwh = 0.0;           // the max_deliverable LP's stored energy
  int sessions_departed = 0;
  int sessions_fully_servable = 0;            // departed sessions the leave-first LP fills
  double sessions_fully_servable_share = 1.0; // of the departed (1 when none departed)
  double max_deliverable_departed_kwh = 0.0;  // what the leave-first LP delivers to the departed
  int sessions_arrived_before_window = 0;
  WindowLpSolution max_lp, servable_lp;
  bool ok() const { return max_lp.ok() && servable_lp.ok(); }
};

DayDeliverable ComputeDayDeliverable(const WindowLp& lp, const IpoptOptions& options);

}  // namespace pevsched
