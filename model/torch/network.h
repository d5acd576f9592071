// The DGN network in LibTorch (SPEC §8; Jiang et al. 2018): training and reference inference.
// Same architecture and tensor names as core/dgn_eigen.h.
#ifndef UAVCR_MODEL_TORCH_NETWORK_H_
#define UAVCR_MODEL_TORCH_NETWORK_H_

#include <torch/torch.h>

#include <string>
#include <vector>

#include "core/dgn_eigen.h"

namespace uavcr::model {

class DgnNetImpl : public torch::nn::Module {
 public:
  // Throws std::invalid_argument when ValidateDgnConfig(config) reports a problem.
  explicit DgnNetImpl(const DgnConfig& config);

  // obs: [B, N, obs_dim]; adjacency: [B, N, N] with 1 where j is in B+i (self loops
  // included; padded agents have only their self loop). Returns [B, N, num_actions].
  torch::Tensor forward(torch::Tensor obs, torch::Tensor adjacency);

  const DgnConfig& config() const { return config_; }

 private:
  DgnConfig config_;
  // Submodules are registered under the names of DgnTensorShapes().
  std::vector<torch::nn::Linear> encoder_;
  std::vector<torch::nn::Linear> query_, key_, value_, out_;
  torch::nn::Linear q_head_{nullptr};
};
TORCH_MODULE(DgnNet);

// Copies between the network's parameters and named tensors (the weights-file and Eigen form).
// Export copies to CPU float32; biases become [out, 1].
NamedTensors ExportTensors(DgnNet& net);
// Fails (false, *error set) on a missing name or a shape mismatch; extra names are an error
// too. Copies without recording autograd history, onto the parameters' device.
bool ImportTensors(DgnNet& net, const NamedTensors& tensors, std::string* error);

// Samples of different sizes padded into one batch. Padded agents get zero observations and
// only their self loop, so they never change a real agent's Q values.
struct PaddedBatch {
  torch::Tensor obs;         // [B, N_max, obs_dim] float32
  torch::Tensor adjacency;   // [B, N_max, N_max] float32
  torch::Tensor agent_mask;  // [B, N_max] float32, 1 for real agents
};
// obs[b]: n_b x obs_dim, adjacency[b]: n_b x n_b (both FeatureMatrix, as for DgnEigen).
// n_max = 0 pads to the largest n_b. Throws std::invalid_argument on mismatched sizes.
PaddedBatch PadBatch(const std::vector<const FeatureMatrix*>& obs,
                     const std::vector<const FeatureMatrix*>& adjacency, int n_max = 0);

// A FeatureMatrix (rows x cols) as a [rows, cols] float32 tensor (a copy) and back.
torch::Tensor ToTensor(const FeatureMatrix& m);
FeatureMatrix ToFeatureMatrix(const torch::Tensor& t);  // t: 2-D, any float dtype/device

}  // namespace uavcr::model

#endif  // UAVCR_MODEL_TORCH_NETWORK_H_
