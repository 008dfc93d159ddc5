#include "core/graph/graph.hpp"

#include <algorithm>
#include <cassert>
#include <climits>
#include <cstdint>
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
    while (head < tail) {
      const int u = queue_[head++];
      for (int k = adj_.offset[u]; k < adj_.offset[u + 1]; ++k) {
        const int v = adj_.neighbor[k];
        if (dist_[v] >= 0) continue;
        dist_[v] = dist_[u] + 1;
        queue_[tail++] = v;
      }
    }
    return dist_[queue_[tail - 1]];
  }
  const std::vector<int>& dist() const { return dist_; }

 private:
  const Adjacency& adj_;
  std::vector<int> dist_;
  std::vector<int> queue_;
};

int Degree(const Adjacency& adj, int v) { return adj.offset[v + 1] - adj.offset[v]; }

bool IsTwoRegular(const Adjacency& adj) {
  for (int v = 0; v + 1 < static_cast<int>(adj.offset.size()); ++v)
    if (Degree(adj, v) != 2) return false;
  return true;
}

// Per-node eccentricity bounds for the bounding-diameters search.
struct EccentricityBounds {
  std::vector<int> lower;
  std::vector<int> upper;
};

// The candidate with the largest upper (or smallest lower) bound; ties go to the higher degree,
// whose search tightens more bounds.
int PickCandidate(const Adjacency& adj, const std::vector<int>& candidates,
                  const EccentricityBounds& b, bool by_upper) {
  auto better = [&](int v, int best) {
    const int kv = by_upper ? b.upper[v] : -b.lower[v];
    const int kb = by_upper ? b.upper[best] : -b.lower[best];
    return kv != kb ? kv > kb : Degree(adj, v) > Degree(adj, best);
  };
  int best = candidates.front();
  for (int v : candidates)
    if (better(v, best)) best = v;
  return best;
}

// Largest eccentricity among `sources` (stopping early at `cap`, a known upper bound), 64
// searches at a time: bit k of a node's word marks that search k has reached it, so one sweep
// over the edges advances 64 frontiers by a level. On a small-diameter graph this costs about
// diameter/64 of a plain search per source. (Wider lanes measured no faster: the sweep is
// bound by the neighbour gathers, not by the ORs.)
int MaxEccentricityBitParallel(const Adjacency& adj, const std::vector<int>& sources, int cap) {
  const int n = static_cast<int>(adj.offset.size()) - 1;
  std::vector<uint64_t> visited(n), frontier(n), next(n);
  int max_ecc = 0;
  for (size_t first = 0; first < sources.size() && max_ecc < cap; first += 64) {
    const size_t batch = std::min<size_t>(64, sources.size() - first);
    const uint64_t all = batch == 64 ? ~uint64_t{0} : (uint64_t{1} << batch) - 1;
    std::fill(visited.begin(), visited.end(), 0);
    std::fill(frontier.begin(), frontier.end(), 0);
    for (size_t k = 0; k < batch; ++k)
      frontier[sources[first + k]] = visited[sources[first + k]] = uint64_t{1} << k;
    for (int level = 1;; ++level) {
      uint64_t any = 0;
      for (int v = 0; v < n; ++v) {
        next[v] = 0;
        if (visited[v] == all) continue;  // reached by the whole batch already
        uint64_t reach = 0;
        for (int k = adj.offset[v]; k < adj.offset[v + 1]; ++k) reach |= frontier[adj.neighbor[k]];
        next[v] = reach & ~visited[v];
        any |= next[v];
      }
      if (any == 0) break;
      max_ecc = std::max(max_ecc, level);
      for (int v = 0; v < n; ++v) visited[v] |= next[v];
      frontier.swap(next);
    }
  }
  return max_ecc;
}

// Bounding diameters (Takes & Kosters, 2011): each search from v bounds every eccentricity,
// max(d, ecc(v) - d) <= ecc(w) <= ecc(v) + d with d = d(v, w), and a node whose upper bound
// cannot beat the best diameter so far stops being a candidate. On paths, trees, lattices and
// hub graphs a few searches settle it. On expanders (most eccentricities equal) a search
// prunes almost nothing; once it prunes fewer than the 64/diameter sources a bit-parallel
// sweep covers per search, the remaining candidates go to MaxEccentricityBitParallel.
int BoundingDiameter(const Adjacency& adj) {
  const int n = static_cast<int>(adj.offset.size()) - 1;
  EccentricityBounds b{std::vector<int>(n, 0), std::vector<int>(n, INT_MAX)};
  std::vector<int> candidates(n);
  std::iota(candidates.begin(), candidates.end(), 0);
  int d_lower = 0, d_upper = INT_MAX;
  constexpr int kWindow = 8;  // searches over which the pruning rate is judged
  size_t window_start = candidates.size();
  Bfs search(adj);
  for (int iteration = 1; d_lower < d_upper && !candidates.empty(); ++iteration) {
    const int v = PickCandidate(adj, candidates, b, iteration % 2 == 1);
    const int ecc = search.Eccentricity(v);
    d_upper = std::min(d_upper, 2 * ecc);
    for (int w : candidates) {
      const int d = search.dist()[w];
      b.lower[w] = std::max({b.lower[w], d, ecc - d});
      b.upper[w] = std::min(b.upper[w], ecc + d);
      d_lower = std::max(d_lower, b.lower[w]);
    }
    // Dropped candidates all have upper <= d_lower, so the survivors bound the diameter.
    int max_upper = d_lower;
    std::erase_if(candidates, [&](int w) {
      const bool done = b.lower[w] == b.upper[w] ||
                        (b.upper[w] <= d_lower && 2 * b.lower[w] >= d_upper);
      if (!done) max_upper = std::max(max_upper, b.upper[w]);
      return done;
    });
    d_upper = std::min(d_upper, max_upper);
    if (iteration % kWindow != 0) continue;
    const size_t pruned = window_start - candidates.size();
    window_start = candidates.size();
    if (d_lower < d_upper && pruned * std::max(d_lower, 1) < 64 * kWindow)
      return std::max(d_lower, MaxEccentricityBitParallel(adj, candidates, d_upper));
  }
  return d_lower;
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
  return BoundingDiameter(adj);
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
