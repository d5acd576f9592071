// The per-episode training log (episodes.csv): every figure the paper plots (SPEC §9), one
// row per training episode, plus the unmitigated figures of the same scenario. The advised
// actions are counted per action of the model's set, one column each, named by the action in
// lower case: the paper's set gives the columns left,none,right.
#ifndef UAVCR_TRAINER_EPISODE_LOG_H_
#define UAVCR_TRAINER_EPISODE_LOG_H_

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/action_set.h"

namespace uavcr::trainer {

struct EpisodeRow {
  int episode = 0;  // global, from 0
  int stage = 0;
  int agents = 0;
  int non_cooperative = 0;
  double reward = 0.0;  // team reward summed over the decisions (unscaled)
  int los_events = 0;
  int los_steps = 0;
  int nmac = 0;
  std::array<int, kMaxActions> actions{};  // advised actions, by index of the action set
  double epsilon = 0.0;
  double loss = 0.0;        // mean loss of the episode's updates; NaN when there were none
  int unmitigated_los = 0;  // `none` on the same scenario
  int unmitigated_los_steps = 0;
  int decisions = 0;
  double wall_s = 0.0;  // training wall time at the end of the episode
};

// The action columns' names of `actions`: lower-case action names.
std::vector<std::string> ActionColumns(const ActionSet& actions);
std::string CsvHeader(const std::vector<std::string>& action_columns);
// The row's first `num_actions` action counts are written.
std::string CsvRow(const EpisodeRow& row, int num_actions);
// A row as numbers and back (rank 0 gathers the other ranks' rows so): every field, exactly.
std::vector<double> RowToDoubles(const EpisodeRow& row);
// Precondition: n == RowToDoubles(any).size().
EpisodeRow RowFromDoubles(const double* values, size_t n);
// Rows of a file written with CsvHeader/CsvRow, and (when not null) its action columns.
absl::StatusOr<std::vector<EpisodeRow>> ReadEpisodeCsv(
    const std::filesystem::path& path, std::vector<std::string>* action_columns = nullptr);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_EPISODE_LOG_H_
