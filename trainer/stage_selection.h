// The choice of a stage's published weights, and when a stage stops, on the validation seed
// domain only (core/scenario.h): every `every` episodes of a stage the acting network flies
// `episodes` greedy episodes of the stage's own mix from the validation domain (the first
// ones of the stage-end validation set). The best check (higher solved rate, then fewer LoS
// per episode, then the earlier) is what the stage publishes and what the next stage starts
// from; `patience` checks in a row without a better one end the stage early.
//
// DQN's greedy policy can change a lot between nearby updates, so the last weights of a
// stage need not be its best.
#ifndef UAVCR_TRAINER_STAGE_SELECTION_H_
#define UAVCR_TRAINER_STAGE_SELECTION_H_

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/dgn_eigen.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "trainer/curriculum.h"

namespace uavcr::trainer {

struct SelectionOptions {
  int every = 0;       // episodes of a stage between checks; 0: no selection (the last weights)
  int episodes = 200;  // validation episodes of each check
  int patience = 0;    // > 0: this many checks in a row without a better one end the stage
};

struct SelectionScore {
  double solved_rate = 0.0;
  double los_per_episode = 0.0;

  // Strictly better: a tie keeps the earlier check.
  bool BetterThan(const SelectionScore& other) const;
  bool operator==(const SelectionScore&) const = default;
};

// Where a stage's selection stands; saved with every checkpoint.
struct SelectionState {
  int checks = 0;
  int best_episode = -1;  // stage episode of the best check; -1: none yet
  SelectionScore best;
  int stale = 0;        // checks since the best
  int last_check = -1;  // stage episode of the last check

  bool operator==(const SelectionState&) const = default;
};

// One line of the checkpoint's state.txt ("selection ..."), and back.
std::string SelectionStateToString(const SelectionState& s);
absl::StatusOr<SelectionState> SelectionStateFromString(const std::string& text);

// A stage's validation checks (rank 0 scores them; every rank records their outcome).
class StageSelection {
 public:
  StageSelection(SelectionOptions options, uint64_t validation_seed)
      : options_(options), validation_seed_(validation_seed) {}

  bool enabled() const { return options_.every > 0; }
  const SelectionOptions& options() const { return options_; }
  const SelectionState& state() const { return state_; }
  void set_state(const SelectionState& s) { state_ = s; }

  // The next stage: no check yet.
  void Reset() { state_ = SelectionState{}; }
  // Whether a check is due after a round moved the stage from `before` to `after` episodes.
  bool Due(int before, int after) const;
  // Greedy figures of `net` on the check set of stage `stage_index` (rank 0; the set is
  // drawn once per stage).
  SelectionScore Score(int stage_index, const Stage& stage, std::shared_ptr<const DgnEigen> net,
                       FeatureSet features, const SeparationParams& separation,
                       const ActionSet& actions, const SimOptions& sim);
  // Records a check at `stage_episode`; returns whether it is the new best. Ranks other than
  // 0 pass the outcome rank 0 found (`improved`) and no score.
  bool Record(int stage_episode, const SelectionScore& score);
  void RecordOutcome(int stage_episode, bool improved);
  // `patience` checks in a row without a better one.
  bool Exhausted() const;

 private:
  SelectionOptions options_;
  uint64_t validation_seed_;
  SelectionState state_;
  int set_stage_ = -1;  // the stage whose set `scenarios_` holds
  std::vector<Scenario> scenarios_;
};

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_STAGE_SELECTION_H_
