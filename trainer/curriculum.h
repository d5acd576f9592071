// The training curriculum (SPEC §9): stages of a number of UAVs and episodes, each stage
// starting from the previous stage's weights. Default = the paper's: 10,000 episodes with
// 3 UAVs, then 10,000 with 4.
//
// Text form: `agents:episodes[:non_cooperative]` joined by commas, e.g. "3:10000,4:10000".
// File form: one stage a line, `agents episodes [non_cooperative]`; '#' starts a comment.
#ifndef UAVCR_TRAINER_CURRICULUM_H_
#define UAVCR_TRAINER_CURRICULUM_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace uavcr::trainer {

struct Stage {
  int agents = 3;
  int episodes = 0;
  int non_cooperative = 0;  // UAVs of each scenario that take no advice
};

inline constexpr char kPaperCurriculum[] = "3:10000,4:10000";

absl::StatusOr<std::vector<Stage>> ParseCurriculum(const std::string& text);
absl::StatusOr<std::vector<Stage>> ReadCurriculumFile(const std::string& path);
// A file path when such a file exists, else the text form.
absl::StatusOr<std::vector<Stage>> CurriculumFromArg(const std::string& arg);
std::string CurriculumToString(const std::vector<Stage>& stages);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_CURRICULUM_H_
