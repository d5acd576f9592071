// The evaluation set of every front door (`uavcr-train eval`, `uavcr-baselines`,
// `uavcr-sim fly` and `uavcr-sim scenarios`): generated from a seed (core's EvalScenarios:
// the held-out evaluation seed domain, or the validation domain when asked) or read from a
// scenario file (io/scenario_file.h).
//
// One rule for both sources: every scenario holds at least one UAV that takes advice. For a
// generated set that is agents >= 2 and 0 <= non_cooperative < agents; for a file, every
// scenario has a cooperative UAV. A scenario of non-cooperative UAVs only has no pair that
// counts (the simulator never counts a pair of two non-cooperative UAVs), so every policy,
// "none" included, would score it as solved.
// Errors name the flag that set the value (`--non-cooperative=4 must be in [0, --agents=4)`),
// or the file and the scenario.
//
// Thread-safe (reads a file, no shared state).
#ifndef UAVCR_IO_EVAL_SET_H_
#define UAVCR_IO_EVAL_SET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/scenario.h"

namespace uavcr::io {

// What the flags ask for.
struct EvalSetSpec {
  int agents = 3;
  // Generated: how many scenarios. From a file: at most this many (the first ones).
  int episodes = 1000;
  uint64_t seed = 1;
  int non_cooperative = 0;
  // Of a generated set: kEval for the figures that are reported, kValidate for choices
  // (hyper-parameters, the version to serve). Never kTrain.
  SeedDomain domain = SeedDomain::kEval;
  std::string scenarios_file;  // empty: generated
  // The flag that sets `episodes`, as its error names it (`uavcr-sim scenarios`: "count").
  std::string episodes_flag = "episodes";
};

struct EvalSet {
  // At least one. Every scenario is named: a file's unnamed ones become "scenario <i>".
  std::vector<Scenario> scenarios;
  std::string source;  // "generated", or the scenario file's path
  // Generated: the spec's. From a file (which may mix sizes): the largest scenario's UAV
  // count and the most non-cooperative UAVs of any scenario.
  int agents = 0;
  int non_cooperative = 0;
  uint64_t seed = 0;  // the spec's (unused by a file)
  SeedDomain domain = SeedDomain::kEval;  // the spec's (unused by a file)
};

// INVALID_ARGUMENT when the spec or the file breaks the rule; the file's own errors
// (io/scenario_file.h); INTERNAL when generation finds no scenario for a seed.
absl::StatusOr<EvalSet> MakeEvalSet(const EvalSetSpec& spec);

}  // namespace uavcr::io

#endif  // UAVCR_IO_EVAL_SET_H_
