#pragma once
// problem.json: the instance in full, so that an independent solver can re-solve it.
#include <nlohmann/json.hpp>

#include "core/graph/graph.hpp"
#include "core/problem/problem.hpp"

namespace pevsched {

nlohmann::json CostToJson(const AgentCost& cost);
nlohmann::json GraphToJson(const Graph& graph);
nlohmann::json ProblemToJson(const Problem& problem, const Graph& graph);

}  // namespace pevsched
