// The training curriculum (SPEC §9): stages, each starting from the previous stage's weights.
// Default = the paper's: 10,000 episodes with 3 UAVs, then 10,000 with 4. A stage may mix
// (issue 13): each episode draws its number of UAVs from a range, its non-cooperative UAVs
// from a share, and whether it flies an Algorithm 1 encounter or a city patch
// (trainer/episode_mix.h does the drawing).
//
// Text form: stages joined by commas; a stage is fields joined by colons,
//   AGENTS:EPISODES[:FIELD]...
//   AGENTS    N (every episode has N UAVs) or LO-HI (each draws N uniformly in [LO, HI]); >= 2
//   EPISODES  a positive count
//   FIELD     each at most once, in any order:
//     K          K non-cooperative UAVs in every episode (the original third field: only
//                right after EPISODES); K < the stage's fewest UAVs
//     nc=K       the same, by name
//     nc-share=P each episode's count of non-cooperative UAVs is P x its N, rounded down or
//                up at random so that its mean is P x N, and never above N - 1; 0 <= P < 1;
//                not with K / nc=K
//     city=P     the share of episodes that fly a city patch (core/city_patch.h) instead of
//                an Algorithm 1 encounter; 0 <= P <= 1
//     density=D  UAVs per square kilometre of those patches; 0 < D <= 8 (default 4); only
//                with city=P > 0
//   e.g. "3:10000,4:10000" (the paper's), "4:8000:1", "2-10:5000:nc-share=0.3:city=0.5".
//   An empty stage (a comma at an end, or two in a row) is refused, naming its position.
// File form: one stage a line, its fields separated by ':' or blanks
// ("2-10 5000 nc-share=0.3 city=0.5"); '#' starts a comment.
// CurriculumToString gives the text form back, so that parsing it gives the same stages;
// stages of the original form print as they always have ("3:10000,4:100:1").
#ifndef UAVCR_TRAINER_CURRICULUM_H_
#define UAVCR_TRAINER_CURRICULUM_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/city_patch.h"

namespace uavcr::trainer {

struct Stage {
  int agents = 3;      // UAVs of an episode; of a range, the fewest
  int agents_max = 3;  // of a range, the most (== agents: every episode has `agents`)
  int episodes = 0;
  int non_cooperative = 0;  // UAVs of each scenario that take no advice
  // > 0: instead of non_cooperative, each episode draws its count from this share.
  double non_cooperative_share = 0.0;
  double city_share = 0.0;  // episodes on a city patch instead of Algorithm 1
  double density_per_km2 = kPatchDensityPerKm2;

  // Whether episodes differ in more than their seed (then they need the mixing draw).
  bool Mixed() const {
    return agents_max != agents || non_cooperative_share > 0.0 || city_share > 0.0;
  }
  bool operator==(const Stage&) const = default;
};

inline constexpr char kPaperCurriculum[] = "3:10000,4:10000";

absl::StatusOr<std::vector<Stage>> ParseCurriculum(const std::string& text);
absl::StatusOr<std::vector<Stage>> ReadCurriculumFile(const std::string& path);
// A file path when such a file exists, else the text form. A value that looks like a path (a
// '/', a file extension such as ".txt" at its end, or no ':') and names no file is refused as
// "<arg>: no such file", not read as a stage list.
absl::StatusOr<std::vector<Stage>> CurriculumFromArg(const std::string& arg);
std::string StageToString(const Stage& stage);
std::string CurriculumToString(const std::vector<Stage>& stages);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_CURRICULUM_H_
