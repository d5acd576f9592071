#include "trainer/environment.h"

#include <numeric>
#include <utility>

#include "core/dgn_eigen.h"
#include "core/policy.h"

namespace uavcr::trainer {

TrainEnv::TrainEnv(EnvOptions options) : options_(std::move(options)) {}

SimOptions TrainEnv::sim_options() const {
  SimOptions sim;
  sim.separation = options_.separation;
  return sim;
}

void TrainEnv::Reset(const Traffic& initial) {
  sim_.emplace(initial, sim_options());
  all_nodes_.resize(initial.size());
  std::iota(all_nodes_.begin(), all_nodes_.end(), 0);
  Observe();
}

void TrainEnv::Observe() {
  const Traffic& traffic = sim_->traffic();
  obs_.num_agents = traffic.size();
  obs_.graph = BuildConflictGraph(traffic, options_.separation);
  obs_.features =
      ComputeFeatures(options_.features, obs_.graph, traffic, all_nodes_, options_.separation);
  obs_.adjacency = AdjacencyWithSelfLoops(obs_.graph, all_nodes_);
  const std::vector<bool> mask = AdvisedMask(obs_.graph, traffic);
  obs_.advised.assign(mask.begin(), mask.end());
}

const std::vector<double>& TrainEnv::Step(const std::vector<int>& actions) {
  const Traffic& traffic = sim_->traffic();
  Decision decision = HoldAll(traffic, options_.actions.size());
  for (int i = 0; i < traffic.size(); ++i) {
    if (!obs_.advised[i]) continue;
    UavDecision& d = decision.uavs[i];
    d.advised = true;
    SetAction(options_.actions, traffic.uavs[i], actions[i], &d);
  }
  sim_->Apply(decision);
  sim_->StepToNextDecision();
  Observe();
  // Paper §4.3.3: the reward of a decision is read from the state it led to.
  rewards_ = ComputeRewards(obs_.graph, sim_->traffic(), options_.separation.radius_m,
                            options_.reward_weights);
  for (double& r : rewards_) r *= options_.reward_scale;
  return rewards_;
}

}  // namespace uavcr::trainer
