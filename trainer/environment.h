// The training environment: one scenario flown by the simulator with the decision loop of
// core/episode.h (graph at every decision with the training separation, features of all N
// UAVs, advisories only for AdvisedMask UAVs, reward after stepping to the next decision).
// Kept apart from the learner so that it has no LibTorch dependency.
#ifndef UAVCR_TRAINER_ENVIRONMENT_H_
#define UAVCR_TRAINER_ENVIRONMENT_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "core/action_set.h"
#include "core/conflict_graph.h"
#include "core/features.h"
#include "core/reward.h"
#include "core/simulator.h"
#include "core/traffic.h"

namespace uavcr::trainer {

struct EnvOptions {
  FeatureSet features = FeatureSet::kRelative;
  // Graph, features and reward use this; LoS/NMAC figures use its radius and heights.
  SeparationParams separation{};
  RewardWeights reward_weights{};
  double reward_scale = 1.0;  // multiplies every r_i (the loss sees scaled rewards)
  // What the agents' actions do (core/action_set.h); the network has one output per action.
  ActionSet actions = ActionSet::Paper();
};

// What the agents see at one decision.
struct Observation {
  int num_agents = 0;
  FeatureMatrix features;        // N x FeatureDim
  FeatureMatrix adjacency;       // N x N, self loops included
  std::vector<uint8_t> advised;  // AdvisedMask
  ConflictGraph graph;
};

class TrainEnv {
 public:
  explicit TrainEnv(EnvOptions options);

  void Reset(const Traffic& initial);
  const Observation& observation() const { return obs_; }
  // Applies `actions` (indexed by UAV; only advised UAVs' entries are used), steps to the
  // next decision and observes. Returns the per-UAV rewards of the new state (scaled).
  const std::vector<double>& Step(const std::vector<int>& actions);
  bool Done() const { return sim_->Done(); }
  const EpisodeStats& stats() const { return sim_->stats(); }
  const Traffic& traffic() const { return sim_->traffic(); }
  const EnvOptions& options() const { return options_; }
  SimOptions sim_options() const;

 private:
  void Observe();

  EnvOptions options_;
  std::optional<Simulator> sim_;
  Observation obs_;
  std::vector<int> all_nodes_;
  std::vector<double> rewards_;
};

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_ENVIRONMENT_H_
