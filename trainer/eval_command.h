// `uavcr-train eval`: greedy evaluation of a model directory (loaded through
// model::LoadModel: the same Eigen DgnPolicy the service serves) against `mvp`,
// `mvp_continuous` and `none` on the same held-out scenarios: generated ones of the
// evaluation seed domain (--domain validate: of the validation domain, for choices that must
// not read the reported figures; --stage: a curriculum stage's mix, trainer/episode_mix.h), or
// those of a scenario file (--scenarios, the JSON that
// `uavcr-sim scenarios` writes and `uavcr-sim fly --scenarios` flies). Prints the table of
// report/summary.h; --json writes its JSON (keys agents, episodes, seed, non_cooperative,
// scenarios, domain (generated sets),
// policies.{dgn,mvp,mvp_continuous,none}.{solved_rate, los_per_episode,
// los_steps_per_episode, nmac_episodes, mean_abs_deviation_deg, ...}). A flag given that the
// set does not use (--episodes, --agents, --non-cooperative with --stage; --agents,
// --non-cooperative, --seed, --domain with --scenarios) is a usage error saying why.
#ifndef UAVCR_TRAINER_EVAL_COMMAND_H_
#define UAVCR_TRAINER_EVAL_COMMAND_H_

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "cli/flag_table.h"
#include "core/params.h"
#include "core/scenario.h"

namespace uavcr::trainer {

struct EvalCommandOptions {
  std::string model_dir;  // required
  int agents = 3;
  int episodes = 1000;  // with a file: at most this many of its scenarios
  uint64_t seed = 1;
  SeedDomain domain = SeedDomain::kEval;  // kEval or kValidate
  int non_cooperative = 0;
  double lookahead_s = 0.0;           // 0: the model's
  double baseline_lookahead_s = 0.0;  // > 0: also mvp at this look-ahead
  // A curriculum stage (trainer/curriculum.h): its mix, its EPISODES the set's size.
  std::string stage;
  std::string scenarios_path;
  std::string json_path;
  std::string svg_dir;
  int svg_episodes = 20;
  // Every policy followed by resumption (core/resume.h); the policies keep their names.
  bool resume = true;
  // Simulated time per episode: the paper's 60 s, or longer to see advised UAVs come back.
  double episode_length_s = kEpisodeLengthS;
};

const cli::FlagTable<EvalCommandOptions>& EvalFlags();
// Evaluates and prints; exit 0, or 1 with the error on `err`.
int RunEvalCommand(const EvalCommandOptions& options, std::ostream& out, std::ostream& err);
// argv[0] is "eval", flags follow.
int EvalCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_EVAL_COMMAND_H_
