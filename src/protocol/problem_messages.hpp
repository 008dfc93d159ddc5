#pragma once
// An agent's cost as an agent_problem_t and back: pev-benchmark rebuilds the horizon's problem
// from the messages alone, so its optimum does not depend on having the same config files.
#include <string>
#include <vector>

#include "core/problem/problem.hpp"
#include "pev/agent_problem_t.hpp"

namespace pevsched {

// Fills everything but the header.
pev::agent_problem_t AgentProblemMessage(const Problem& problem, const AgentMatrix& x0, int agent);

// Agents ordered by sender id 0..n (the grid agent last); b is P(t) from the announcement.
bool ProblemFromMessages(const std::vector<pev::agent_problem_t>& agents,
                         const std::vector<double>& b, Problem* problem, std::string* error);

}  // namespace pevsched
