// DGN inference in Eigen (SPEC §8): the serving hot path, with no LibTorch. Computes the same
// forward pass as core/dgn/network.h from the same weights (agreement to 1e-5 is tested).
//
//   h0 = encoder(obs)                          per agent
//   h_{k+1} = relation_k(h_k, adj)             multi-head dot-product attention over B+i
//   Q = head([h0, h1, ..., hL])                per agent, num_actions values
//
// Thread safety: DgnEigen and DgnPolicy are immutable after construction; Forward is const
// and allocates only its own temporaries.
#ifndef UAVCR_CORE_DGN_EIGEN_H_
#define UAVCR_CORE_DGN_EIGEN_H_

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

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
// weights file. Names are defined in core/dgn_eigen.cc and shared with core/dgn/network.cc.
using NamedTensors = std::map<std::string, FeatureMatrix>;

// The tensor names and shapes a config needs, in a fixed order.
std::vector<std::pair<std::string, std::pair<int, int>>> DgnTensorShapes(const DgnConfig& config);

class DgnEigen {
 public:
  // Fails (returns nullptr and sets *error) when a tensor is missing or has the wrong shape.
  static std::unique_ptr<DgnEigen> Create(const DgnConfig& config, NamedTensors tensors,
                                          std::string* error);

  const DgnConfig& config() const { return config_; }
  // obs: N x obs_dim; adjacency: N x N, 1 where j is in B+i (self loops included).
  // Returns N x num_actions Q values.
  FeatureMatrix Forward(const FeatureMatrix& obs, const FeatureMatrix& adjacency) const;

 private:
  DgnEigen() = default;
  DgnConfig config_;
  NamedTensors tensors_;
};

// The DGN as a Policy: for each connected component of the conflict graph, features of its
// UAVs, adjacency from the edges plus self loops, Forward, argmax per advised UAV.
// Non-cooperative UAVs are in the graph (their features say so) but get no advisory.
class DgnPolicy final : public Policy {
 public:
  DgnPolicy(std::shared_ptr<const DgnEigen> net, FeatureSet features, SeparationParams separation);
  std::string Name() const override { return "dgn"; }
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;
  const SeparationParams& separation() const { return separation_; }
  FeatureSet features() const { return features_; }

 private:
  std::shared_ptr<const DgnEigen> net_;
  FeatureSet features_;
  SeparationParams separation_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_DGN_EIGEN_H_
