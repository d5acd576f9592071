// DGN inference in Eigen (SPEC §8): the serving hot path, with no LibTorch. Computes the same
// forward pass as model/torch/network.h from the same weights (agreement to 1e-5 is tested).
//
//   h0 = encoder(obs)                          per agent
//   h_{k+1} = relation_k(h_k, adj)             multi-head dot-product attention over B+i
//   Q = head([h0, h1, ..., hL])                per agent, num_actions values
//
// encoder: Linear(obs_dim, encoder_hidden_dim) + ReLU, Linear(encoder_hidden_dim, hidden_dim)
//   + ReLU (encoder_hidden_dim = 0: one Linear(obs_dim, hidden_dim) + ReLU).
// relation_k: per head, q = ReLU(Wq h), k = ReLU(Wk h), v = ReLU(Wv h) (heads * head_dim
//   wide, head m is columns [m * head_dim, (m + 1) * head_dim)), as in PKU-RL/DGN and
//   pytorch_DGN; a_ij = softmax_j over adjacency(i, j) != 0 of q_i . k_j / sqrt(head_dim);
//   out_i = ReLU(Wo concat_m(sum_j a_ij v_j) + bo).
// head: Linear((1 + relation_layers) * hidden_dim, num_actions), no activation.
// A row with no non-zero adjacency entry attends uniformly to all agents (the torch forward
// does the same); such a row is never a real agent, which always has its self loop.
//
// Thread safety: DgnEigen and DgnPolicy are immutable after construction; Forward is const.
// Its temporaries live in per-thread scratch space that grows to the largest N the thread has
// seen (about 4.5 KB per agent for the default config) and is then reused.
#ifndef UAVCR_CORE_DGN_EIGEN_H_
#define UAVCR_CORE_DGN_EIGEN_H_

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/conflict_graph.h"
#include "core/cpa.h"
#include "core/features.h"
#include "core/policy.h"

namespace uavcr {

struct DgnConfig {
  int obs_dim = 0;
  int encoder_hidden_dim = 128;
  int hidden_dim = 128;
  int heads = 8;
  int head_dim = 16;
  int relation_layers = 2;
  int num_actions = kNumActions;
};

// Named row-major float tensors (Linear weights are [out, in], biases [out, 1]), as in the
// weights file. Names are defined in core/dgn_eigen.cc and shared with model/torch/network.cc.
using NamedTensors = std::map<std::string, FeatureMatrix>;

// The tensor names and shapes a config needs, in a fixed order:
//   encoder_0.weight/.bias [, encoder_1.weight/.bias],
//   relation_<k>_query / _key / _value / _out .weight/.bias for k = 0..relation_layers-1,
//   q_head.weight/.bias.
// The names are also the torch parameter names of model/torch/network.h.
std::vector<std::pair<std::string, std::pair<int, int>>> DgnTensorShapes(const DgnConfig& config);

// Empty when the config is usable, else what is wrong (e.g. "heads=0 must be positive").
std::string ValidateDgnConfig(const DgnConfig& config);

// Deterministic random weights for `config` (uniform +-1/sqrt(fan_in), as torch's Linear
// default), for tests, benchmarks and golden inputs.
NamedTensors RandomDgnTensors(const DgnConfig& config, uint64_t seed);

// N x N adjacency of `nodes` (traffic indices; row/column r is nodes[r]): 1 on the diagonal
// and for each edge of `graph` joining two of them, 0 elsewhere.
FeatureMatrix AdjacencyWithSelfLoops(const ConflictGraph& graph, const std::vector<int>& nodes);

// Index of the largest of q[0..n); ties go to the lowest index (Action::kLeft first).
int ArgmaxAction(const float* q, int n);

class DgnEigen {
 public:
  // Fails (returns nullptr and sets *error) when a tensor is missing or has the wrong shape.
  static std::unique_ptr<DgnEigen> Create(const DgnConfig& config, NamedTensors tensors,
                                          std::string* error);

  const DgnConfig& config() const { return config_; }
  const NamedTensors& tensors() const { return tensors_; }
  // obs: N x obs_dim; adjacency: N x N, non-zero where j is in B+i (self loops included).
  // Returns N x num_actions Q values. N = 0 gives a 0 x num_actions result. Dimension
  // mismatches are programming errors (checked by assertion in debug builds only).
  FeatureMatrix Forward(const FeatureMatrix& obs, const FeatureMatrix& adjacency) const;
  // The same into *q (resized to N x num_actions): no heap allocation once the calling
  // thread's scratch space and *q are large enough.
  void ForwardInto(const FeatureMatrix& obs, const FeatureMatrix& adjacency,
                   FeatureMatrix* q) const;

 private:
  struct Linear;
  struct Layers;
  DgnEigen() = default;
  DgnConfig config_;
  NamedTensors tensors_;
  // Column-major transposed copies of the weights laid out for the forward pass.
  std::shared_ptr<const Layers> layers_;
};

inline constexpr char kDgnPolicyName[] = "dgn";

// The DGN as a Policy: for each connected component of the conflict graph, features of its
// UAVs, adjacency from the edges plus self loops, Forward, argmax per advised UAV.
// Non-cooperative UAVs are in the graph (their features say so) but get no advisory.
// Features are normalised by the standard the policy was built with (the model's: what it was
// trained for), whatever standard the graph was detected with.
// Scores are the component's Q values; ties go to the lowest action index; the target track
// (and speed, vertical speed) is what the action set's action commands (core/action_set.h).
class DgnPolicy final : public Policy {
 public:
  // Precondition (throws std::invalid_argument otherwise): net is non-null and
  // net->config().obs_dim == FeatureDim(features) and num_actions == actions.size().
  DgnPolicy(std::shared_ptr<const DgnEigen> net, FeatureSet features, SeparationParams separation,
            ActionSet actions = ActionSet::Paper());
  std::string Name() const override { return kDgnPolicyName; }
  bool continuous() const override { return false; }
  const ActionSet& actions() const override { return actions_; }
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;
  // A component's features, adjacency and Q values involve its UAVs alone.
  bool DecidesByComponent() const override { return true; }
  void DecideComponent(const ConflictGraph& graph, const Traffic& traffic,
                       const std::vector<int>& component, Decision* d) const override;
  const SeparationParams& separation() const { return separation_; }
  FeatureSet features() const { return features_; }
  const std::shared_ptr<const DgnEigen>& net() const { return net_; }

 private:
  std::shared_ptr<const DgnEigen> net_;
  FeatureSet features_;
  SeparationParams separation_;
  ActionSet actions_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_DGN_EIGEN_H_
