// A small DGN with deterministic random weights for tests of what runs around the network
// (policies, the shield, the registry): 16 wide, two heads of 4, no encoder layer, so it
// builds and runs in microseconds. Header-only; include from the repository root.
#ifndef UAVCR_TESTS_SUPPORT_SMALL_DGN_H_
#define UAVCR_TESTS_SUPPORT_SMALL_DGN_H_

#include <cstdint>
#include <memory>
#include <string>

#include "core/dgn_eigen.h"
#include "core/features.h"

namespace uavcr::test_support {

// Null, with *error set, when DgnEigen::Create refuses the weights.
inline std::shared_ptr<const DgnEigen> SmallDgnNet(FeatureSet features, int num_actions,
                                                   uint64_t seed, std::string* error) {
  DgnConfig config;
  config.obs_dim = FeatureDim(features);
  config.num_actions = num_actions;
  config.hidden_dim = 16;
  config.encoder_hidden_dim = 0;
  config.heads = 2;
  config.head_dim = 4;
  return DgnEigen::Create(config, RandomDgnTensors(config, seed), error);
}

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_SMALL_DGN_H_
