#pragma once
// Topologies of docs/design.md §2.7 and their weights. Every random choice takes a seed.
#include <cstdint>
#include <string>

#include "core/graph/graph.hpp"

namespace pevsched {

enum class Topology { kErdosRenyi, kRing, kPath, kStar, kComplete, kGrid2d, kRandomRegular };
const char* ToString(Topology t);
bool ParseTopology(const std::string& name, Topology* out);

// `network.topology: auto` (docs/design.md §2.7): Erdős–Rényi with p up to this many nodes,
// where the paper's p = 0.2 gives a degree near a bounded graph's (about 8 at 40 nodes); above
// it random regular of `degree`, where a fixed p would grow the degree, and the deliveries per
// iteration, as n; unless p itself keeps G(n, p) sparse (a mean degree p(n - 1) of at most
// twice `degree`), so that a p chosen for a large n (1.5e-4 at 10^5 nodes) is drawn, not ignored.
inline constexpr const char* kAutoTopologyName = "auto";
inline constexpr int kAutoDenseMaxNodes = 100;
inline Topology AutoTopology(int nodes, double p, int degree) {
  const bool sparse_enough = p * (nodes - 1) <= 2.0 * degree;
  return nodes <= kAutoDenseMaxNodes || sparse_enough ? Topology::kErdosRenyi : Topology::kRandomRegular;
}

enum class WeightKind { kUniform, kMetropolisHastings, kRandomRange };
const char* ToString(WeightKind k);
bool ParseWeightKind(const std::string& name, WeightKind* out);

// Attempted double-edge swaps per edge in one random_regular draw. Degree-preserving swap chains
// are empirically mixed after about 10 accepted swaps per edge (Milo et al. 2003; Ray, Pinar and
// Seshadhri 2012); in a sparse graph nearly every attempt is accepted, so 30 leaves a margin.
inline constexpr int kSwitchesPerEdge = 30;

struct GraphOptions {
  Topology topology = Topology::kErdosRenyi;
  int nodes = 40;
  double p = 0.2;           // Erdős–Rényi edge probability
  int grid_rows = 0;        // 2-D grid: rows x cols = nodes; 0 picks the squarest factorisation
  // Random regular: every node has exactly `degree` neighbours (2 <= degree < nodes, nodes *
  // degree even), so the deliveries per iteration grow as n, not n^2 as for a fixed p.
  int degree = 6;
  int max_redraws = 10000;  // Erdős–Rényi and random regular are redrawn until connected
  // false keeps the first Erdős–Rényi draw even if disconnected: large sparse G(n, p) (average
  // degree 8 at n = 1e5 expects ~34 isolated nodes) is then usable for kernel benchmarks.
  bool require_connected = true;
  WeightKind weights = WeightKind::kUniform;
  double weight = 1.0;      // uniform value
  double weight_lo = 0.5;   // random range
  double weight_hi = 1.5;
  uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

// Builds the graph; returns false with *error set if it cannot (e.g. Erdős–Rényi or random
// regular stays disconnected after max_redraws, or a grid shape that does not fit).
// Random regular starts from a circulant d-regular graph and applies kSwitchesPerEdge * |E|
// seeded double-edge swaps per draw (random_regular.hpp), so it is near-uniform over d-regular
// simple graphs; a disconnected draw is switched again.
bool MakeGraph(const GraphOptions& options, Graph* graph, std::string* error);

// Sets W from the structure: uniform, Metropolis–Hastings 1/(1+max(d_i,d_j)), or random in
// [lo, hi] (seeded).
void AssignWeights(WeightKind kind, double uniform, double lo, double hi, uint64_t seed,
                   Graph* graph);

// Adds a hub node linked to every existing node (the PEV grid agent); returns its index.
int AddHub(Graph* graph, double weight);

}  // namespace pevsched
