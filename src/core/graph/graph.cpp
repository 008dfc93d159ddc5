#include "core/graph/graph.hpp"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <vector>

namespace pevsched {
namespace {

// Union-find with path halving and union by size: connectivity in near-linear time, which
// matters because Erdős–Rényi redraws test it once per draw at up to 1e5 nodes.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n), size_(n, 1), sets_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void Unite(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    --sets_;
  }
  int sets() const { return sets_; }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
  int sets_;
};

// Breadth-first search that reuses its buffers, since the diameter runs many of them.
class Bfs {
 public:
  explicit Bfs(const Adjacency& adj)
      : adj_(adj), dist_(adj.offset.size() - 1, -1), queue_(adj.offset.size() - 1) {}

  // Eccentricity of `source`; dist() and farthest() then describe this search.
  int Eccentricity(int source) {
    std::fill(dist_.begin(), dist_.end(), -1);
    size_t head = 0, tail = 0;
    queue_[tail++] = source;
    dist_[source] = 0;
    while (head < tail) {
      const int u = queue_[head++];
      for (int k = adj_.offset[u]; k < adj_.offset[u + 1]; ++k) {
        const int v = adj_.neighbor[k];
        if (dist_[v] >= 0) continue;
        dist_[v] = dist_[u] + 1;
        queue_[tail++] = v;
      }
    }
    farthest_ = queue_[tail - 1];
    return dist_[farthest_];
  }
  const std::vector<int>& dist() const { return dist_; }
  int farthest() const { return farthest_; }

  // From `node`, `steps` hops back towards the last source along a shortest path.
  int WalkBack(int node, int steps) const {
    for (; steps > 0; --steps)
      for (int k = adj_.offset[node]; k < adj_.offset[node + 1]; ++k)
        if (dist_[adj_.neighbor[k]] == dist_[node] - 1) {
          node = adj_.neighbor[k];
          break;
        }
    return node;
  }

 private:
  const Adjacency& adj_;
  std::vector<int> dist_;
  std::vector<int> queue_;
  int farthest_ = 0;
};

int Degree(const Adjacency& adj, int v) { return adj.offset[v + 1] - adj.offset[v]; }

int HighestDegreeNode(const Adjacency& adj) {
  int best = 0;
  for (int v = 1; v + 1 < static_cast<int>(adj.offset.size()); ++v)
    if (Degree(adj, v) > Degree(adj, best)) best = v;
  return best;
}

bool IsTwoRegular(const Adjacency& adj) {
  for (int v = 0; v + 1 < static_cast<int>(adj.offset.size()); ++v)
    if (Degree(adj, v) != 2) return false;
  return true;
}

// iFUB (Crescenzi et al., 2013): exact, but usually needs only a handful of searches instead
// of one per node, which keeps the diameter affordable at 1e5 nodes. Once every node deeper
// than `level` (from a root) has been searched from, the pairs left unmeasured both lie within
// `level` of the root, hence at most 2*level apart: stop when the lower bound reaches that.
// A double sweep picks the root in the middle of a long path, where the fringe is thin.
int FringeDiameter(const Adjacency& adj) {
  Bfs search(adj);
  search.Eccentricity(HighestDegreeNode(adj));
  int lower = search.Eccentricity(search.farthest());
  const int root = search.WalkBack(search.farthest(), lower - lower / 2);

  int level = search.Eccentricity(root);
  std::vector<std::vector<int>> fringe(level + 1);
  for (int v = 0; v < static_cast<int>(search.dist().size()); ++v)
    fringe[search.dist()[v]].push_back(v);

  lower = std::max(lower, level);
  for (; level > 0 && lower < 2 * level; --level)
    for (int v : fringe[level]) lower = std::max(lower, search.Eccentricity(v));
  return lower;
}

}  // namespace

double Graph::MaxWeightedDegree() const {
  if (nodes <= 0) return 0.0;
  std::vector<double> degree(nodes, 0.0);
  for (const Edge& e : edges) {
    degree[e.i] += e.w;
    degree[e.j] += e.w;
  }
  return *std::max_element(degree.begin(), degree.end());
}

int Graph::Diameter() const {
  if (nodes <= 1) return 0;
  if (!IsConnected()) return -1;
  const Adjacency adj(*this);
  // Every node of a cycle has the same eccentricity, which defeats any pruning by bounds
  // (n BFS, O(n^2)); a connected 2-regular graph is a cycle, so use its closed form.
  if (IsTwoRegular(adj)) return nodes / 2;
  return FringeDiameter(adj);
}

bool Graph::IsConnected() const { return pevsched::IsConnected(nodes, edges); }

Adjacency::Adjacency(const Graph& g) : offset(g.nodes + 1, 0) {
  // Counting sort by endpoint: each undirected edge is listed under both of its ends.
  for (const Edge& e : g.edges) {
    ++offset[e.i + 1];
    ++offset[e.j + 1];
  }
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  neighbor.resize(offset.back());
  edge.resize(offset.back());
  std::vector<int> next(offset.begin(), offset.end() - 1);
  for (int k = 0; k < static_cast<int>(g.edges.size()); ++k) {
    const Edge& e = g.edges[k];
    neighbor[next[e.i]] = e.j;
    edge[next[e.i]++] = k;
    neighbor[next[e.j]] = e.i;
    edge[next[e.j]++] = k;
  }
}

bool IsConnected(int nodes, const std::vector<Edge>& edges) {
  if (nodes <= 1) return true;
  // Fewer than n-1 edges can never span n nodes; skip the union-find.
  if (edges.size() + 1 < static_cast<size_t>(nodes)) return false;
  DisjointSets sets(nodes);
  for (const Edge& e : edges) {
    assert(e.i >= 0 && e.i < nodes && e.j >= 0 && e.j < nodes);
    sets.Unite(e.i, e.j);
    if (sets.sets() == 1) return true;
  }
  return false;
}

}  // namespace pevsched
