// The DGN network in LibTorch (SPEC §8; Jiang et al. 2018): training and reference inference.
// Same architecture and tensor names as core/dgn_eigen.h.
#ifndef UAVCR_CORE_DGN_NETWORK_H_
#define UAVCR_CORE_DGN_NETWORK_H_

#include <torch/torch.h>

#include "core/dgn_eigen.h"

namespace uavcr::dgn {

class DgnNetImpl : public torch::nn::Module {
 public:
  explicit DgnNetImpl(const DgnConfig& config);

  // obs: [B, N, obs_dim]; adjacency: [B, N, N] with 1 where j is in B+i (self loops
  // included; padded agents have only their self loop). Returns [B, N, num_actions].
  torch::Tensor forward(torch::Tensor obs, torch::Tensor adjacency);

  const DgnConfig& config() const { return config_; }

 private:
  DgnConfig config_;
  // Submodules are registered under the names of DgnTensorShapes().
};
TORCH_MODULE(DgnNet);

// Copies between the network's parameters and named tensors (the weights-file and Eigen form).
NamedTensors ExportTensors(DgnNet& net);
// Fails (false, *error set) on a missing name or a shape mismatch.
bool ImportTensors(DgnNet& net, const NamedTensors& tensors, std::string* error);

}  // namespace uavcr::dgn

#endif  // UAVCR_CORE_DGN_NETWORK_H_
