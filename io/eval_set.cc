#include "io/eval_set.h"

#include <algorithm>
#include <exception>
#include <utility>

#include "absl/strings/str_cat.h"
#include "io/scenario_file.h"

namespace uavcr::io {

absl::StatusOr<EvalSet> MakeEvalSet(const EvalSetSpec& spec) {
  if (spec.episodes <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", spec.episodes_flag, "=", spec.episodes, " must be positive"));
  }
  EvalSet set;
  set.seed = spec.seed;
  set.domain = spec.domain;
  if (spec.scenarios_file.empty()) {
    if (spec.agents < 2) {
      return absl::InvalidArgumentError(absl::StrCat("--agents=", spec.agents, " is below 2"));
    }
    if (spec.non_cooperative < 0 || spec.non_cooperative >= spec.agents) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--non-cooperative=", spec.non_cooperative, " must be in [0, --agents=", spec.agents,
          "): a scenario needs a UAV that takes advice"));
    }
    if (spec.domain == SeedDomain::kTrain) {
      return absl::InvalidArgumentError("an evaluation set never flies training seeds");
    }
    try {
      set.scenarios =
          EvalScenarios(spec.agents, spec.episodes, spec.seed, spec.non_cooperative, spec.domain);
    } catch (const std::exception& e) {
      return absl::InternalError(absl::StrCat("scenario generation failed: ", e.what()));
    }
    set.source = "generated";
    set.agents = spec.agents;
    set.non_cooperative = spec.non_cooperative;
    return set;
  }

  absl::StatusOr<std::vector<Scenario>> read = ReadScenarioFile(spec.scenarios_file);
  if (!read.ok()) return read.status();
  set.scenarios = *std::move(read);
  if (set.scenarios.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--scenarios ", spec.scenarios_file, ": no scenarios"));
  }
  if (static_cast<int>(set.scenarios.size()) > spec.episodes) set.scenarios.resize(spec.episodes);
  for (size_t i = 0; i < set.scenarios.size(); ++i) {
    Scenario& s = set.scenarios[i];
    if (s.name.empty()) s.name = absl::StrCat("scenario ", i);
    const int n = s.traffic.size();
    const int k = s.traffic.non_cooperative();
    if (k >= n) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--scenarios ", spec.scenarios_file, ": scenario[", i, "] \"", s.name, "\": ", k,
          " of its ", n, " UAVs are non-cooperative: a scenario needs a UAV that takes advice"));
    }
    set.agents = std::max(set.agents, n);
    set.non_cooperative = std::max(set.non_cooperative, k);
  }
  set.source = spec.scenarios_file;
  return set;
}

}  // namespace uavcr::io
