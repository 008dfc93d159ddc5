#include "core/graph/edge_schedule.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "core/noise/counter_rng.hpp"

namespace pevsched {
namespace {

// Counter-hash tag of the dropout draws; the fleet recomputes them from the same inputs.
constexpr uint64_t kDropoutTag = 0xD0;

// Checks every window [k, k+B) of `length` graphs, where edges_at(k, out) appends the edges
// of G(k). Shorter sequences are checked as one union, so a short test horizon still says
// something.
template <typename EdgesAt>
bool WindowsConnected(int nodes, int64_t length, int B, EdgesAt edges_at) {
  if (B < 1) return false;
  const int64_t window = std::min<int64_t>(B, length);
  std::vector<Edge> merged;
  for (int64_t start = 0; start == 0 || start + window <= length; ++start) {
    merged.clear();
    for (int64_t k = start; k < start + window; ++k) edges_at(k, &merged);
    if (!IsConnected(nodes, merged)) return false;
  }
  return true;
}

}  // namespace

bool EdgeScheduleOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (switching_groups < 1) return fail("network: switching_groups must be >= 1");
  // dropout = 1 would remove every link at every iteration.
  if (!(dropout >= 0.0 && dropout < 1.0)) return fail("network: dropout must be in [0, 1)");
  return true;
}

EdgeSchedule::EdgeSchedule(const Graph& graph, const EdgeScheduleOptions& options)
    : groups_(std::max(options.switching_groups, 1)),
      dropout_(options.dropout),
      seed_(options.seed),
      group_(graph.edges.size(), 0) {
  // Round-robin by edge index: with edges sorted by (i, j), neighbouring links of a node land
  // in different groups, so each G(k) is sparse everywhere rather than missing a whole region,
  // and the groups differ in size by at most one.
  for (size_t e = 0; e < group_.size(); ++e) group_[e] = static_cast<int>(e % groups_);
}

bool EdgeSchedule::Dropped(int edge, int64_t iteration) const {
  const uint64_t bits = HashCounter(seed_, static_cast<uint64_t>(edge),
                                    static_cast<uint64_t>(iteration), kDropoutTag, 0, 0);
  return ToOpenUnit(bits) < dropout_;
}

std::vector<Edge> EdgeSchedule::ActiveEdges(const Graph& graph, int64_t iteration) const {
  std::vector<Edge> active;
  for (int e = 0; e < static_cast<int>(graph.edges.size()); ++e)
    if (IsActive(e, iteration)) active.push_back(graph.edges[e]);
  return active;
}

bool IsBConnected(int nodes, const std::vector<std::vector<Edge>>& sequence, int B) {
  return WindowsConnected(nodes, static_cast<int64_t>(sequence.size()), B,
                          [&](int64_t k, std::vector<Edge>* out) {
                            const auto& g = sequence[k];
                            out->insert(out->end(), g.begin(), g.end());
                          });
}

bool IsBConnected(const Graph& graph, const EdgeSchedule& schedule, int B, int64_t iterations) {
  // Streams G(k) from the schedule instead of materialising the whole sequence, which would
  // take iterations x edges memory on a large graph.
  return WindowsConnected(graph.nodes, iterations, B,
                          [&](int64_t k, std::vector<Edge>* out) {
                            for (int e = 0; e < static_cast<int>(graph.edges.size()); ++e)
                              if (schedule.IsActive(e, k)) out->push_back(graph.edges[e]);
                          });
}

}  // namespace pevsched
