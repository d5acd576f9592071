// `uavcr-train train`: DQN training of the DGN over a curriculum (SPEC §8, §9). Each stage
// starts from the previous stage's weights and ends by publishing its model as the next
// consecutive version under <model_root>/<name>/, after a quick greedy validation: the
// stage's own mix (trainer/episode_mix.h) drawn from the validation seed domain, never from
// the evaluation domain whose figures are reported (core/scenario.h).
//
// Reproducible: the same options and seed give the same episodes (torch::manual_seed for
// the initial weights; our own generator for epsilon-greedy and replay sampling; scenarios
// from the training seed domain, trainer/episode_mix.h). Acting uses the Eigen forward on
// exported weights.
#ifndef UAVCR_TRAINER_TRAIN_H_
#define UAVCR_TRAINER_TRAIN_H_

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "trainer/curriculum.h"
#include "trainer/environment.h"
#include "trainer/learner.h"
#include "trainer/rank_group.h"
#include "trainer/stage_selection.h"

namespace uavcr::trainer {

struct TrainOptions {
  std::vector<Stage> curriculum;
  uint64_t seed = 1;
  std::filesystem::path out_dir = "train_out";
  std::filesystem::path model_root;  // empty: do not publish
  std::string name = "dgn";
  int64_t first_version = 0;  // 0: the next free version
  LearnerOptions learner;
  std::string backend = "eigen";  // learner: eigen | torch
  EnvOptions env;
  int replay_capacity = 100000;
  int batch = 64;
  int learn_start = 1000;  // transitions in the replay before the first update
  int train_every = 1;     // decisions (with an advised UAV) between update rounds
  int updates_per_step = 1;
  double eps_start = 1.0;
  double eps_end = 0.05;
  int eps_decay_episodes = 2000;    // linear, per stage
  double eps_start_finetune = 0.3;  // stages after the first start here
  // Mixed into the episodes of stages with no non-cooperative UAVs of their own (neither a
  // count nor a share), with probability non_cooperative_share.
  int non_cooperative = 0;
  double non_cooperative_share = 0.5;
  int checkpoint_every = 0;      // episodes; 0: only at stage ends
  std::filesystem::path resume;  // a previous --out dir to continue from
  int max_episodes = 0;          // > 0: checkpoint and stop after this many episodes of this run
  int stage_eval_episodes = 200;  // of the validation set at each stage's end
  uint64_t validation_seed = 1;   // base seed of the validation domain
  // Checks within each stage on the validation domain: the stage publishes its best (and
  // the next stage starts from it); off by default (the stage's last weights).
  SelectionOptions select;
  // "shield": the verifying shield (core/shield.h) checks each decision's epsilon-greedy
  // actions in a share of the episodes (teacher_share) and flies its choice where it
  // overrides them; those rows are marked taught (LearnerOptions::margin_weight). "": none.
  std::string teacher;
  double teacher_share = 1.0;
  // With a teacher: the network flies its own epsilon-greedy actions in the watched episodes
  // too, and the teacher's choices only label the rows it would have changed (Transition::
  // labels), as DAgger does (Ross et al., 2011): the states learnt from are the network's
  // own, not those of a shield it will not have when served.
  bool student_flies = false;
  bool progress = true;
  std::string command_line;
  std::vector<std::string> hyperparameters;  // key=value, recorded in the model
};

// `ranks` (null: this process alone) makes the run one rank of a data-parallel group; every
// rank calls this with the same options. Rank r flies scenario episodes g + r of each round
// of ranks->size() episodes with its own generator (seeded by seed and r) into its own replay
// buffer; after each round all ranks take the same number of gradient steps (the mean of
// what each one's --train-every cadence asked for), each on its own minibatch, with the
// gradients averaged, so the weights stay the same bits on every rank. Rank 0 logs every
// rank's episodes, evaluates and publishes; rank r > 0 writes only its checkpoints, under
// <out>/rank<r>/ (and resumes from <resume>/rank<r>/). An episode's loss in the log is then
// that of the steps taken after the round before it.
absl::Status RunTraining(const TrainOptions& options, RankGroup* ranks = nullptr);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_TRAIN_H_
