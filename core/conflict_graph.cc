#include "core/conflict_graph.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace uavcr {
namespace {

// Union-find with path halving and union by smaller root index (deterministic).
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void Union(int x, int y) {
    x = Find(x);
    y = Find(y);
    if (x == y) return;
    if (y < x) std::swap(x, y);
    parent_[y] = x;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace

ConflictGraph::ConflictGraph(int num_nodes, std::vector<Conflict> edges,
                             const SeparationParams& separation)
    : num_nodes_(num_nodes),
      separation_(separation),
      edges_(std::move(edges)),
      node_edges_(num_nodes) {
  // A malformed edge list is a programming error (see the header's precondition).
  for (size_t k = 0; k < edges_.size(); ++k) {
    const Conflict& c = edges_[k];
    if (c.a < 0 || c.a >= c.b || c.b >= num_nodes_) {
      throw std::invalid_argument("ConflictGraph: edge[" + std::to_string(k) + "] (" +
                                  std::to_string(c.a) + ", " + std::to_string(c.b) +
                                  ") needs 0 <= a < b < num_nodes=" + std::to_string(num_nodes_));
    }
    node_edges_[c.a].push_back(static_cast<int>(k));
    node_edges_[c.b].push_back(static_cast<int>(k));
  }
}

std::vector<int> ConflictGraph::Neighbors(int node) const {
  std::vector<int> out;
  out.reserve(node_edges_[node].size());
  for (int k : node_edges_[node]) {
    const Conflict& c = edges_[k];
    out.push_back(c.a == node ? c.b : c.a);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> ConflictGraph::ActiveNodes() const {
  std::vector<int> out;
  for (int i = 0; i < num_nodes_; ++i) {
    if (!node_edges_[i].empty()) out.push_back(i);
  }
  return out;
}

std::vector<std::vector<int>> ConflictGraph::Components() const {
  DisjointSets sets(num_nodes_);
  for (const Conflict& c : edges_) sets.Union(c.a, c.b);
  // The root of each set is its smallest node, so scanning nodes in order meets the roots in
  // the order of their components' smallest node.
  std::vector<int> slot(num_nodes_, -1);
  std::vector<std::vector<int>> out;
  for (int i = 0; i < num_nodes_; ++i) {
    if (node_edges_[i].empty()) continue;
    const int root = sets.Find(i);
    if (slot[root] < 0) {
      slot[root] = static_cast<int>(out.size());
      out.emplace_back();
    }
    out[slot[root]].push_back(i);
  }
  return out;
}

ConflictGraph BuildConflictGraph(const Traffic& traffic, const SeparationParams& params) {
  return ConflictGraph(traffic.size(), DetectConflicts(traffic, params), params);
}

std::vector<CompoundConflict> FindCompoundConflicts(const ConflictGraph& graph,
                                                    double min_overlap_fraction) {
  const std::vector<Conflict>& edges = graph.edges();
  const int m = static_cast<int>(edges.size());
  // Windows clipped to start now: the part of a conflict still ahead.
  std::vector<double> start(m), end(m);
  for (int k = 0; k < m; ++k) {
    start[k] = std::max(edges[k].geometry.t_in_s, 0.0);
    end[k] = edges[k].geometry.t_out_s;
  }
  DisjointSets sets(m);
  std::vector<int> order;
  for (int node = 0; node < graph.num_nodes(); ++node) {
    // Sweep the node's conflicts by start time: a later-starting conflict can only overlap
    // an earlier one if it starts before that one ends.
    order = graph.EdgesOf(node);
    std::sort(order.begin(), order.end(),
              [&](int x, int y) { return start[x] != start[y] ? start[x] < start[y] : x < y; });
    for (size_t p = 0; p < order.size(); ++p) {
      const int e1 = order[p];
      for (size_t q = p + 1; q < order.size() && start[order[q]] < end[e1]; ++q) {
        const int e2 = order[q];
        if (sets.Find(e1) == sets.Find(e2)) continue;
        // SPEC §3: overlap by more than the fraction of the SHORTER of the two windows.
        const double overlap = std::min(end[e1], end[e2]) - std::max(start[e1], start[e2]);
        const double shorter = std::min(end[e1] - start[e1], end[e2] - start[e2]);
        if (overlap > 0.0 && overlap > min_overlap_fraction * shorter) sets.Union(e1, e2);
      }
    }
  }

  std::vector<int> slot(m, -1);
  std::vector<CompoundConflict> out;
  for (int k = 0; k < m; ++k) {
    const int root = sets.Find(k);
    if (slot[root] < 0) {
      slot[root] = static_cast<int>(out.size());
      CompoundConflict c;
      c.t_start_s = start[k];
      c.t_end_s = end[k];
      out.push_back(std::move(c));
    }
    CompoundConflict& c = out[slot[root]];
    c.edges.push_back(k);  // ascending: k increases
    c.t_start_s = std::min(c.t_start_s, start[k]);
    c.t_end_s = std::max(c.t_end_s, end[k]);
  }
  // UAVs by ascending node, each once per compound, so no sort is needed.
  for (int node = 0; node < graph.num_nodes(); ++node) {
    for (int k : graph.EdgesOf(node)) {
      std::vector<int>& uavs = out[slot[sets.Find(k)]].uavs;
      if (uavs.empty() || uavs.back() != node) uavs.push_back(node);
    }
  }
  // Two compound conflicts may share their smallest UAV (one UAV in two conflicts that do
  // not overlap in time): order by the UAV lists, then the edge lists.
  std::sort(out.begin(), out.end(), [](const CompoundConflict& x, const CompoundConflict& y) {
    return x.uavs != y.uavs ? x.uavs < y.uavs : x.edges < y.edges;
  });
  return out;
}

}  // namespace uavcr
