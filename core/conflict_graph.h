// Traffic as a graph (SPEC §3): nodes are UAVs, an edge joins each detected conflict pair.
// Compound conflicts group pairwise conflicts that share a UAV and overlap in time.
#ifndef UAVCR_CORE_CONFLICT_GRAPH_H_
#define UAVCR_CORE_CONFLICT_GRAPH_H_

#include <vector>

#include "core/detection.h"

namespace uavcr {

class ConflictGraph {
 public:
  ConflictGraph() = default;
  // `edges` must have 0 <= a < b < num_nodes (std::invalid_argument otherwise) and no
  // duplicates; they are kept in the given order. `separation` is the standard they were
  // detected with.
  ConflictGraph(int num_nodes, std::vector<Conflict> edges,
                const SeparationParams& separation = {});

  int num_nodes() const { return num_nodes_; }
  // The separation standard of the conflicts: what a policy resolves for.
  const SeparationParams& separation() const { return separation_; }
  const std::vector<Conflict>& edges() const { return edges_; }
  // Indices into edges() of the conflicts of `node`, ascending.
  const std::vector<int>& EdgesOf(int node) const { return node_edges_[node]; }
  int Degree(int node) const { return static_cast<int>(node_edges_[node].size()); }
  // Neighbour node indices, ascending.
  std::vector<int> Neighbors(int node) const;
  // Nodes with at least one edge, ascending.
  std::vector<int> ActiveNodes() const;
  // Connected components of the active nodes; each sorted, ordered by smallest node.
  std::vector<std::vector<int>> Components() const;

 private:
  int num_nodes_ = 0;
  SeparationParams separation_;
  std::vector<Conflict> edges_;
  std::vector<std::vector<int>> node_edges_;
};

// Detects conflicts (broad phase) and builds the graph, which keeps `params`.
ConflictGraph BuildConflictGraph(const Traffic& traffic, const SeparationParams& params);

struct CompoundConflict {
  std::vector<int> uavs;   // sorted traffic indices
  std::vector<int> edges;  // sorted indices into ConflictGraph::edges()
  double t_start_s = 0.0;  // earliest clipped t_in of its conflicts
  double t_end_s = 0.0;    // latest t_out
};

// Two conflicts belong to the same compound conflict when they share a UAV and their
// windows, clipped to start no earlier than now (t >= 0), overlap by more than
// `min_overlap_fraction` of the shorter clipped window (SPEC §3; Koca et al.). The relation
// is closed transitively. A lone conflict is a compound conflict of two UAVs.
// Ordered by smallest UAV index (ties, when one UAV has conflicts at separate times: by the
// whole `uavs` list, then `edges`, lexicographically). Cost O(sum over nodes of deg log deg
// + the pairs of a node's conflicts that overlap in time).
std::vector<CompoundConflict> FindCompoundConflicts(
    const ConflictGraph& graph, double min_overlap_fraction = kCompoundOverlapFraction);

}  // namespace uavcr

#endif  // UAVCR_CORE_CONFLICT_GRAPH_H_
