#include "centralised/ipopt_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "centralised/qp_model.hpp"

namespace pevsched {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt treats |bound| >= 1e19 (nlp_*_bound_inf) as absent.
constexpr double kIpoptInf = 2e19;

double ToIpoptBound(double v) { return std::isfinite(v) ? v : (v > 0 ? kIpoptInf : -kIpoptInf); }

// What finalize_solution hands back.
struct QpResult {
  Eigen::VectorXd y;
  Eigen::VectorXd row_multipliers;  // Ipopt's λ, Lagrangian f + λ'g
  double objective = 0.0;
  bool finalized = false;
};

// The QP as an Ipopt NLP: constant diagonal Hessian, constant Jacobian.
class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const QpModel& model, Eigen::VectorXd start, QpResult* result)
      : model_(model), start_(std::move(start)), result_(result) {
    for (int j = 0; j < model_.num_vars(); ++j)
      if (model_.hessian_diag[j] != 0.0) hessian_vars_.push_back(j);
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = model_.num_vars();
    m = model_.num_rows();
    nnz_jac_g = static_cast<Index>(model_.triplets.size());
    nnz_h_lag = static_cast<Index>(hessian_vars_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = ToIpoptBound(model_.var_lower[j]);
      x_u[j] = ToIpoptBound(model_.var_upper[j]);
    }
    for (Index r = 0; r < m; ++r) {
      g_l[r] = ToIpoptBound(model_.row_lower[r]);
      g_u[r] = ToIpoptBound(model_.row_upper[r]);
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;  // we only ever supply a primal start
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = start_;
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    obj_value = QpObjective(model_, Eigen::Map<const Eigen::VectorXd>(x, n));
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    const Eigen::Map<const Eigen::VectorXd> y(x, n);
    Eigen::Map<Eigen::VectorXd>(grad_f, n) = model_.hessian_diag.cwiseProduct(y) + model_.linear;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<Eigen::VectorXd> out(g, m);
    out.setZero();
    for (const auto& e : model_.triplets) out[e.row()] += e.value() * x[e.col()];
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override {
    for (Index k = 0; k < nele_jac; ++k) {
      const auto& e = model_.triplets[k];
      if (values == nullptr) {
        iRow[k] = e.row();
        jCol[k] = e.col();
      } else {
        values[k] = e.value();
      }
    }
    return true;
  }

  // Linear constraints contribute nothing: the Hessian of the Lagrangian is obj_factor·P.
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool,
              Index nele_hess, Index* iRow, Index* jCol, Number* values) override {
    for (Index k = 0; k < nele_hess; ++k) {
      const int j = hessian_vars_[k];
      if (values == nullptr) {
        iRow[k] = j;
        jCol[k] = j;
      } else {
        values[k] = obj_factor * model_.hessian_diag[j];
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result_->y = Eigen::Map<const Eigen::VectorXd>(x, n);
    result_->row_multipliers = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    result_->objective = obj_value;
    result_->finalized = true;
  }

 private:
  const QpModel& model_;
  Eigen::VectorXd start_;
  QpResult* result_;
  std::vector<int> hessian_vars_;
};

IpoptStatus MapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return IpoptStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level: return IpoptStatus::kSolvedToAcceptableLevel;
    case Ipopt::Infeasible_Problem_Detected: return IpoptStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded: return IpoptStatus::kMaxIterations;
    case Ipopt::Search_Direction_Becomes_Too_Small:
    case Ipopt::Diverging_Iterates:
    case Ipopt::Restoration_Failed:
    case Ipopt::Error_In_Step_Computation:
    case Ipopt::Invalid_Number_Detected: return IpoptStatus::kNumericalError;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition: return IpoptStatus::kInvalidProblem;
    case Ipopt::Invalid_Option: return IpoptStatus::kInvalidOptions;
    default: return IpoptStatus::kError;
  }
}

// Ipopt's own name for a return code, for messages.
const char* IpoptReturnName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown Ipopt return status";
}

// Sets every option; false (with the offending name) if Ipopt rejects one.
bool ConfigureIpopt(Ipopt::IpoptApplication* app, const IpoptOptions& options,
                    std::string* error) {
  // Ipopt 3.11 prints its banner at J_INSUPPRESSIBLE and has no "sb" option, so silence comes
  // from the journals: drop the console and re-add it only when output is wanted.
  app->Jnlst()->DeleteAllJournals();
  if (options.print_level > 0)
    app->Jnlst()->AddFileJournal("console", "stdout",
                                 static_cast<Ipopt::EJournalLevel>(options.print_level));
  Ipopt::OptionsList& o = *app->Options();
  bool ok = true;
  auto check = [&](bool set, const char* name) {
    if (!set && ok && error) *error = std::string("Ipopt rejected option ") + name;
    ok = ok && set;
  };
  if (Ipopt::IsValid(app->RegOptions()->GetOption("sb")))
    check(o.SetStringValue("sb", "yes"), "sb");
  check(o.SetNumericValue("tol", options.tolerance), "tol");
  check(o.SetIntegerValue("max_iter", options.max_iterations), "max_iter");
  check(o.SetIntegerValue("print_level", options.print_level), "print_level");
  check(o.SetStringValue("mu_strategy", "adaptive"), "mu_strategy");
  check(o.SetStringValue("hessian_constant", "yes"), "hessian_constant");
  check(o.SetStringValue("jac_c_constant", "yes"), "jac_c_constant");
  check(o.SetStringValue("jac_d_constant", "yes"), "jac_d_constant");
  check(o.SetStringValue("linear_solver", "mumps"), "linear_solver");
  // Ipopt relaxes every bound by 1e-8 by default; epigraphs with v slightly below max(u, 0)
  // would then undercut the true objective, so keep the bounds as stated.
  check(o.SetNumericValue("bound_relax_factor", 0.0), "bound_relax_factor");
  // MUMPS' automatic ordering picks SCOTCH, which segfaults in Debian 12's Scotch 7 on the
  // dense coupling rows (e.g. n = 3000, T = 1); METIS there is Scotch's shim and crashes alike.
  // AMF is robust and was the fastest of AMD/AMF/PORD/QAMD on n = 300, T = 96.
  check(o.SetIntegerValue("mumps_pivot_order", 2), "mumps_pivot_order");
  return ok;
}

// Callers index x_star and lambda_star by (i,t) even after a failure, so size them whenever
// the problem's dimensions make sense.
void SizeOutputs(const Problem& problem, CentralisedSolution* s) {
  if (problem.slots < 1) return;
  if (s->x_star.size() == 0) s->x_star = AgentMatrix::Zero(problem.agents(), problem.slots);
  if (s->lambda_star.size() == 0) s->lambda_star = Eigen::VectorXd::Zero(problem.slots);
}

CentralisedSolution Fail(const Problem& problem, IpoptStatus status, std::string message) {
  CentralisedSolution s;
  s.status = status;
  s.message = std::move(message);
  SizeOutputs(problem, &s);
  return s;
}

// b(t) must vanish where no agent can carry it; otherwise no x is feasible.
bool CheckEmptySlots(const Problem& problem, const QpModel& model, std::string* error) {
  const double scale = std::max(problem.b.cwiseAbs().maxCoeff(), 1.0);
  for (int t : model.empty_slots) {
    if (std::abs(problem.b[t]) > 1e-12 * scale) {
      std::ostringstream os;
      os << "slot " << t << ": no agent is active but b(t) = " << problem.b[t];
      *error = os.str();
      return false;
    }
  }
  return true;
}

// Coupling-row multipliers per slot, with the sign flipped to the marginal price f_i'/a_i.
Eigen::VectorXd SlotPrices(const QpModel& model, const Eigen::VectorXd& row_multipliers) {
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(model.slots);
  for (int t = 0; t < model.slots; ++t)
    if (const int r = model.coupling_row[t]; r >= 0) lambda[t] = -row_multipliers[r];
  return lambda;
}

// One Ipopt run of the QP from `start`: the solve's status, message, time and iterations into
// *s (a CentralisedSolution or a QpSolution), the primal and multipliers into *result.
template <class Solution>
void RunIpopt(const QpModel& model, const IpoptOptions& options, Eigen::VectorXd start, QpResult* result,
              Solution* s) {
  std::string error;
  try {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    if (!ConfigureIpopt(Ipopt::GetRawPtr(app), options, &error) || app->Initialize("") != Ipopt::Solve_Succeeded) {
      s->status = IpoptStatus::kInvalidOptions;
      s->message = error.empty() ? "Ipopt failed to initialise" : error;
      return;
    }
    Ipopt::SmartPtr<Ipopt::TNLP> nlp = new QpTnlp(model, std::move(start), result);
    const auto t0 = std::chrono::steady_clock::now();
    const Ipopt::ApplicationReturnStatus ipopt_status = app->OptimizeTNLP(nlp);
    s->solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    s->status = MapStatus(ipopt_status);
    if (Ipopt::IsValid(app->Statistics())) s->iterations = app->Statistics()->IterationCount();
    if (!s->ok()) s->message = std::string("Ipopt returned ") + IpoptReturnName(ipopt_status);
  } catch (const std::exception& e) {  // e.g. std::bad_alloc on a huge instance
    s->status = IpoptStatus::kError;
    s->message = e.what();
  } catch (...) {  // Ipopt's own exceptions do not derive from std::exception
    s->status = IpoptStatus::kError;
    s->message = "unknown exception from Ipopt";
  }
}

void FillSolution(const Problem& problem, const QpModel& model, const QpResult& result,
                  CentralisedSolution* s) {
  s->x_star = ExtractAgentMatrix(model, result.y);
  s->f_star = TotalCost(problem, s->x_star);
  s->ipopt_objective = result.objective;
  s->lambda_star = SlotPrices(model, result.row_multipliers);
}

}  // namespace

bool IpoptOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("tolerance must be finite, > 0");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (print_level < 0 || print_level > 12) return fail("print_level must be in [0, 12]");
  return true;
}

const char* ToString(IpoptStatus status) {
  switch (status) {
    case IpoptStatus::kSolved: return "solved";
    case IpoptStatus::kSolvedToAcceptableLevel: return "solved_to_acceptable_level";
    case IpoptStatus::kInfeasible: return "infeasible";
    case IpoptStatus::kMaxIterations: return "max_iterations";
    case IpoptStatus::kInvalidProblem: return "invalid_problem";
    case IpoptStatus::kInvalidOptions: return "invalid_options";
    case IpoptStatus::kNumericalError: return "numerical_error";
    case IpoptStatus::kError: return "error";
  }
  return "unknown";
}

std::string CentralisedSolution::BriefReport() const {
  std::ostringstream os;
  os.precision(12);
  os << "Ipopt: " << ToString(status) << ", F* = " << f_star << ", " << iterations
     << " iterations, " << solve_s << " s, " << num_variables << " variables, "
     << num_constraints << " constraints";
  if (!message.empty()) os << " (" << message << ")";
  return os.str();
}

CentralisedSolution SolveCentralised(const Problem& problem, const IpoptOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Fail(problem, IpoptStatus::kInvalidOptions, error);
  QpModel model;
  if (!BuildQpModel(problem, &model, &error))
    return Fail(problem, IpoptStatus::kInvalidProblem, error);
  if (!CheckEmptySlots(problem, model, &error))
    return Fail(problem, IpoptStatus::kInfeasible, error);

  CentralisedSolution s;
  s.num_variables = model.num_vars();
  s.num_constraints = model.num_rows();
  QpResult result;  // outlives the TNLP, which writes into it
  RunIpopt(model, options, LiftToQp(model, EqualShareStart(problem)), &result, &s);
  if (result.finalized) FillSolution(problem, model, result, &s);
  SizeOutputs(problem, &s);
  return s;
}

QpSolution SolveQp(const QpModel& model, const IpoptOptions& options) {
  QpSolution s;
  std::string error;
  if (!options.IsValid(&error)) {
    s.status = IpoptStatus::kInvalidOptions;
    s.message = error;
    return s;
  }
  const int n = model.num_vars(), m = model.num_rows();
  bool sized = model.hessian_diag.size() == n && model.var_lower.size() == n && model.var_upper.size() == n &&
               model.row_upper.size() == m;
  for (const auto& e : model.triplets) sized = sized && e.row() >= 0 && e.row() < m && e.col() >= 0 && e.col() < n;
  for (int j = 0; sized && j < n; ++j) sized = model.hessian_diag[j] >= 0.0 && model.var_lower[j] <= model.var_upper[j];
  if (!sized) {
    s.status = IpoptStatus::kInvalidProblem;
    s.message = "QpModel: sizes, indices, bounds or a negative Hessian entry do not fit";
    return s;
  }
  QpResult result;  // outlives the TNLP, which writes into it
  RunIpopt(model, options, Eigen::VectorXd::Zero(n).cwiseMax(model.var_lower).cwiseMin(model.var_upper), &result, &s);
  if (result.finalized) {
    s.y = result.y;
    s.objective = QpObjective(model, s.y);
  }
  return s;
}

}  // namespace pevsched
