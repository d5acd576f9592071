// `uavcr-train train --preset NAME`: a named recipe, as the flags it stands for. A preset is
// a set of defaults: flags given on the command line or by their environment variable win
// over the preset's (flag > variable > preset > default); the models record the flags'
// values as usual.
//
// paper: the paper as it was (SPEC §4-§9, paper §3.3 and §4): the 8 s look-ahead, the
// [lat, lon, hdg, spd] features, its three actions, the 3 -> 4 UAV curriculum of 10,000
// episodes each, equal reward weights, every agent bootstrapping from O', and the DGN of
// SPEC §8/§11 (encoder MLP to 128, two relation layers of 8 heads of 16, Q head on the 384
// concatenated features).
#ifndef UAVCR_TRAINER_PRESETS_H_
#define UAVCR_TRAINER_PRESETS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace uavcr::trainer {

// The preset's flags as "--name=value", or an error naming the known presets.
absl::StatusOr<std::vector<std::string>> PresetFlags(const std::string& name);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_PRESETS_H_
