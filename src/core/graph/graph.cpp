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

  // Eccentricity of `source`; dist() then holds the hop counts of this search.
  int Eccentricity(int source) {
    std::fill(dist_.begin(), dist_.end(), -1);
    size_t head = 0, tail = 0;
    queue_[tail++] = source;
    dist_[source] = 0;
    int ecc = 0;
    while (head < tail) {
      const int u = queue_[head++];
      ecc = dist_[u];
      for (int k = adj_.offset[u]; k < adj_.offset[u + 1]; ++k) {
        const int v = adj_.neighbor[k];
        if (dist_[v] >= 0) continue;
        dist_[v] = dist_[u] + 1;
        queue_[tail++] = v;
      }
    }
    return ecc;
  }
  const std::vector<int>& dist() const { return dist_; }

 private:
  const Adjacency& adj_;
  std::vector<int> dist_;
  std::vector<int> queue_;
};

int HighestDegreeNode(const Adjacency& adj) {
  int best = 0;
  for (int i = 1; i + 1 < static_cast<int>(adj.offset.size()); ++i)
    if (adj.offset[i + 1] - adj.offset[i] > adj.offset[best + 1] - adj.offset[best]) best = i;
  return best;
}

// iFUB (Crescenzi et al., 2013): exact, but usually needs only a handful of searches instead
// of one per node, which keeps the diameter affordable at 1e5 nodes. Once every node deeper
// than `level` (from a root) has been searched from, the pairs left unmeasured both lie within
// `level` of the root, hence at most 2*level apart: stop when the lower bound reaches that.
int FringeDiameter(const Adjacency& adj) {
  Bfs root_search(adj);
  const int root = HighestDegreeNode(adj);
  int level = root_search.Eccentricity(root);
  const std::vector<int> depth = root_search.dist();

  std::vector<std::vector<int>> fringe(level + 1);
  for (int v = 0; v < static_cast<int>(depth.size()); ++v) fringe[depth[v]].push_back(v);

  Bfs search(adj);
  int lower = level;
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
  return FringeDiameter(Adjacency(*this));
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
