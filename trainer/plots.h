// PNG plots of the paper's four training figures (SPEC §9), drawn by gnuplot from the
// episode log: reward per episode with a moving average; LoS per episode against the
// unmitigated average (dashed); time steps in LoS; action frequencies over the last 200
// episodes of each stage.
#ifndef UAVCR_TRAINER_PLOTS_H_
#define UAVCR_TRAINER_PLOTS_H_

#include <filesystem>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "trainer/episode_log.h"

namespace uavcr::trainer {

// Writes reward.png, los.png, los_steps.png, actions.png (and their data and script files)
// into `out_dir`; actions.png has one bar per action column (episode_log.h). Fails when
// gnuplot is missing or fails.
absl::Status WritePlots(const std::vector<EpisodeRow>& rows,
                        const std::vector<std::string>& action_columns,
                        const std::filesystem::path& out_dir, int moving_average = 100);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_PLOTS_H_
