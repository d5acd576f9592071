// `uavcr-train eval`: greedy evaluation of a model directory (loaded through
// model::LoadModel: the same Eigen DgnPolicy the service serves) against `mvp`,
// `mvp_continuous` and `none` on the same held-out scenarios: generated ones of the
// evaluation seed domain, or those of a scenario file (--scenarios, the JSON that
// `uavcr-sim scenarios` writes and `uavcr-sim fly --scenarios` flies). Prints the table of
// report/summary.h; --json writes its JSON (keys agents, episodes, seed, non_cooperative,
// scenarios,
// policies.{dgn,mvp,mvp_continuous,none}.{solved_rate, los_per_episode,
// los_steps_per_episode, nmac_episodes, mean_abs_deviation_deg, ...}).
#ifndef UAVCR_TRAINER_EVAL_COMMAND_H_
#define UAVCR_TRAINER_EVAL_COMMAND_H_

#include "absl/status/status.h"
#include "cli/flags.h"

namespace uavcr::trainer {

void DefineEvalFlags(cli::Flags& flags);
absl::Status RunEvalCommand(const cli::Flags& flags);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_EVAL_COMMAND_H_
