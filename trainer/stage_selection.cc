#include "trainer/stage_selection.h"

#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "trainer/episode_mix.h"
#include "trainer/evaluation.h"

namespace uavcr::trainer {

bool SelectionScore::BetterThan(const SelectionScore& other) const {
  if (solved_rate != other.solved_rate) return solved_rate > other.solved_rate;
  return los_per_episode < other.los_per_episode;
}

std::string SelectionStateToString(const SelectionState& s) {
  // %.17g: a resumed run compares against the very same doubles.
  return absl::StrFormat("%d %d %.17g %.17g %d %d", s.checks, s.best_episode, s.best.solved_rate,
                         s.best.los_per_episode, s.stale, s.last_check);
}

absl::StatusOr<SelectionState> SelectionStateFromString(const std::string& text) {
  std::istringstream is(text);
  SelectionState s;
  if (!(is >> s.checks >> s.best_episode >> s.best.solved_rate >> s.best.los_per_episode >>
        s.stale >> s.last_check)) {
    return absl::DataLossError(absl::StrCat("selection state \"", text, "\" is not 6 numbers"));
  }
  return s;
}

bool StageSelection::Due(int before, int after) const {
  return enabled() && before / options_.every != after / options_.every;
}

SelectionScore StageSelection::Score(int stage_index, const Stage& stage,
                                     std::shared_ptr<const DgnEigen> net, FeatureSet features,
                                     const SeparationParams& separation, const ActionSet& actions,
                                     const SimOptions& sim) {
  if (set_stage_ != stage_index) {
    Stage set = stage;
    set.episodes = options_.episodes;
    scenarios_ = StageScenarios(set, SeedDomain::kValidate, validation_seed_, options_.episodes);
    set_stage_ = stage_index;
  }
  const DgnPolicy dgn(std::move(net), features, separation, actions);
  const report::PolicyResult r = EvaluatePolicy(dgn, scenarios_, sim);
  return SelectionScore{.solved_rate = r.summary.solved_rate,
                        .los_per_episode = r.summary.los_per_episode};
}

bool StageSelection::Record(int stage_episode, const SelectionScore& score) {
  const bool improved = state_.best_episode < 0 || score.BetterThan(state_.best);
  if (improved) state_.best = score;
  RecordOutcome(stage_episode, improved);
  return improved;
}

void StageSelection::RecordOutcome(int stage_episode, bool improved) {
  ++state_.checks;
  state_.last_check = stage_episode;
  if (improved) {
    state_.best_episode = stage_episode;
    state_.stale = 0;
  } else {
    ++state_.stale;
  }
}

bool StageSelection::Exhausted() const {
  return options_.patience > 0 && state_.stale >= options_.patience;
}

}  // namespace uavcr::trainer
