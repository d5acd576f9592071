#include "trainer/eval_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/model_store.h"
#include "io/eval_set.h"
#include "io/text_file.h"
#include "report/episode_svg.h"
#include "core/dgn_eigen.h"
#include "core/mvp.h"
#include "core/policy_registry.h"
#include "core/shield.h"
#include "trainer/evaluation.h"
#include "report/summary.h"

namespace uavcr::trainer {

void DefineEvalFlags(cli::Flags& f) {
  f.Define("model", "", "model version directory (<root>/<name>/<version>)");
  f.Define("agents", "3", "UAVs per scenario");
  f.Define("episodes", "1000", "held-out scenarios (with --scenarios: at most this many)");
  f.Define("seed", "1", "evaluation seed (evaluation seed domain: never a training seed)");
  f.Define("non-cooperative", "0", "UAVs of each scenario that take no advice");
  f.Define("lookahead", "0", "look-ahead of the conflict graph, seconds (0: the model's)");
  f.Define("baseline-lookahead", "0",
           "also run mvp at this look-ahead, reported as mvp_la<S>s (0: no)");
  f.Define("scenarios", "",
           "evaluate on the scenarios of this file (JSON of uavcr.v1.ScenarioSet, as "
           "`uavcr-sim scenarios` writes it) instead of generated ones");
  f.Define("json", "", "write the figures as JSON to FILE");
  f.Define("svg", "", "draw the model's episodes, one SVG each, into DIR");
  f.Define("svg-episodes", "20", "how many episodes --svg draws (the first ones)");
}

// The same pictures as `uavcr-sim fly --svg`, flown in process.
static absl::Status WriteEpisodeSvgs(const Policy& policy, const std::vector<Scenario>& scenarios,
                                     const SimOptions& sim, const cli::Flags& f) {
  long long count = 0;
  if (auto st = f.Int("svg-episodes", &count); !st.ok()) return st;
  const size_t n = std::min(scenarios.size(), static_cast<size_t>(std::max(0LL, count)));
  std::vector<EpisodeResult> flown;
  std::vector<std::string> names;
  for (size_t e = 0; e < n; ++e) {
    flown.push_back(RunEpisode(scenarios[e].traffic, policy, sim, /*keep_trace=*/true));
    names.push_back(scenarios[e].name);
  }
  report::EpisodeSvgOptions svg;
  svg.separation = sim.separation;
  svg.episode_length_s = sim.episode_length_s;
  const std::string dir = f.Str("svg");
  const auto files = report::RenderEpisodeSvgs(flown, names, svg, " (" + policy.Name() + ")");
  if (auto st = io::WriteTextFiles(dir, files); !st.ok()) return st;
  std::printf("wrote %zu SVG files to %s\n", files.size(), dir.c_str());
  return absl::OkStatus();
}

absl::Status RunEvalCommand(const cli::Flags& f) {
  if (f.Str("model").empty()) return absl::InvalidArgumentError("--model DIR is required");
  io::EvalSetSpec setup;
  long long i = 0;
  if (auto st = f.Int("agents", &i); !st.ok()) return st;
  setup.agents = static_cast<int>(i);
  if (auto st = f.Int("episodes", &i); !st.ok()) return st;
  setup.episodes = static_cast<int>(i);
  if (auto st = f.Int("seed", &i); !st.ok()) return st;
  setup.seed = static_cast<uint64_t>(i);
  if (auto st = f.Int("non-cooperative", &i); !st.ok()) return st;
  setup.non_cooperative = static_cast<int>(i);
  double lookahead = 0.0;
  double baseline_lookahead = 0.0;
  if (auto st = f.Double("lookahead", &lookahead); !st.ok()) return st;
  if (auto st = f.Double("baseline-lookahead", &baseline_lookahead); !st.ok()) return st;
  setup.scenarios_file = f.Str("scenarios");
  absl::StatusOr<io::EvalSet> set = io::MakeEvalSet(setup);
  if (!set.ok()) return set.status();
  if (!setup.scenarios_file.empty()) {
    for (const char* ignored : {"agents", "non-cooperative", "seed"}) {
      if (f.IsSet(ignored)) {
        std::fprintf(stderr, "uavcr-train eval: --%s is ignored with --scenarios\n", ignored);
      }
    }
  }
  const std::vector<Scenario>& scenarios = set->scenarios;
  auto model = model::LoadModel(f.Str("model"));
  if (!model.ok()) return model.status();
  SimOptions sim;
  sim.separation.radius_m = model->info.radius_m();
  sim.separation.half_height_m = model->info.half_height_m();
  sim.separation.lookahead_s = lookahead > 0 ? lookahead : model->info.lookahead_s();

  PolicyRegistry policies = PolicyRegistry::Baselines();
  policies.Register(kDgnPolicyName, [net = model->net, features = model->feature_set](
                                        const SeparationParams& separation) {
    return std::make_unique<DgnPolicy>(net, features, separation);
  });
  RegisterShielded(&policies);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<report::PolicyResult> results;
  // The DGN normalises its features by the model's standard, as the service's does. Each
  // resolver beside its shielded twin; none only unshielded.
  for (const char* name : {"dgn", "dgn+shield", "mvp", "mvp+shield", "mvp_continuous",
                           "mvp_continuous+shield", "none"}) {
    results.push_back(EvaluatePolicy(*policies.Make(name, model->separation), scenarios, sim));
  }
  if (baseline_lookahead > 0) {
    SimOptions b = sim;
    b.separation.lookahead_s = baseline_lookahead;
    for (const char* name : {kMvpPolicyName, kMvpContinuousPolicyName}) {
      report::PolicyResult r = EvaluatePolicy(*policies.Make(name, b.separation), scenarios, b);
      r.policy = absl::StrFormat("%s_la%gs", name, baseline_lookahead);
      results.push_back(r);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("model %s/%lld (%s features, look-ahead %g s)\n", model->info.name().c_str(),
              static_cast<long long>(model->info.version()), model->info.feature_set().c_str(),
              sim.separation.lookahead_s);
  report::EvalReport report;
  report.agents = set->agents;
  report.episodes = static_cast<int>(scenarios.size());
  report.seed = set->seed;
  report.non_cooperative = set->non_cooperative;
  report.scenarios = set->source;
  report.policies = results;
  std::fputs(report::FormatEvalTable({report}).c_str(), stdout);
  std::printf("(%zu policies x %zu episodes of %s in %.2f s)\n", results.size(), scenarios.size(),
              setup.scenarios_file.empty() ? "generated scenarios" : set->source.c_str(), wall);
  if (!f.Str("svg").empty()) {
    const auto dgn = policies.Make(kDgnPolicyName, model->separation);
    if (auto st = WriteEpisodeSvgs(*dgn, scenarios, sim, f); !st.ok()) return st;
  }
  if (!f.Str("json").empty()) {
    return io::WriteTextFile(f.Str("json"), report::EvalReportsJson({report}));
  }
  return absl::OkStatus();
}

}  // namespace uavcr::trainer
