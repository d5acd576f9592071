#include "trainer/eval_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/model_store.h"
#include "io/scenario_file.h"
#include "io/text_file.h"
#include "report/episode_svg.h"
#include "core/mvp.h"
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
  const std::string dir = f.Str("svg");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return absl::InvalidArgumentError(absl::StrCat("cannot create ", dir, ": ", ec.message()));
  const size_t n = std::min(scenarios.size(), static_cast<size_t>(std::max(0LL, count)));
  for (size_t e = 0; e < n; ++e) {
    report::EpisodeSvgOptions svg;
    const std::string name =
        scenarios[e].name.empty() ? absl::StrCat("eval seed ", f.Str("seed")) : scenarios[e].name;
    svg.title = absl::StrCat(name, " - episode ", e, " (", policy.Name(), ")");
    svg.separation = sim.separation;
    svg.episode_length_s = sim.episode_length_s;
    const EpisodeResult result = RunEpisode(scenarios[e].traffic, policy, sim, /*keep_trace=*/true);
    const std::string path = absl::StrFormat("%s/episode_%04d.svg", dir, e);
    if (auto st = io::WriteTextFile(path, report::RenderEpisodeSvg(result, svg)); !st.ok()) return st;
  }
  std::printf("wrote %zu SVG files to %s\n", n, dir.c_str());
  return absl::OkStatus();
}

// What the report says of a file's scenarios: their count, the largest UAV count, and the
// non-cooperative UAVs of the scenario that has most of them (a file may mix sizes, unlike
// a generated set).
static void DescribeFileScenarios(const std::vector<Scenario>& scenarios, EvalSetup* setup) {
  setup->episodes = static_cast<int>(scenarios.size());
  setup->agents = 0;
  setup->non_cooperative = 0;
  for (const Scenario& s : scenarios) {
    setup->agents = std::max(setup->agents, s.traffic.size());
    setup->non_cooperative = std::max(setup->non_cooperative, s.traffic.non_cooperative());
  }
}

absl::Status RunEvalCommand(const cli::Flags& f) {
  if (f.Str("model").empty()) return absl::InvalidArgumentError("--model DIR is required");
  EvalSetup setup;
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
  const std::string file = f.Str("scenarios");
  if (setup.episodes <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--episodes=", setup.episodes, " must be positive"));
  }
  if (file.empty()) {
    if (setup.agents < 2) {
      return absl::InvalidArgumentError(absl::StrCat("--agents=", setup.agents, " is below 2"));
    }
    if (setup.non_cooperative < 0 || setup.non_cooperative >= setup.agents) {
      return absl::InvalidArgumentError(
          absl::StrCat("--non-cooperative=", setup.non_cooperative, " must be in [0, --agents)"));
    }
  }
  auto model = model::LoadModel(f.Str("model"));
  if (!model.ok()) return model.status();
  SimOptions sim;
  sim.separation.radius_m = model->info.radius_m();
  sim.separation.half_height_m = model->info.half_height_m();
  sim.separation.lookahead_s = lookahead > 0 ? lookahead : model->info.lookahead_s();

  std::vector<Scenario> scenarios;
  if (file.empty()) {
    scenarios = EvalScenarios(setup.agents, setup.episodes, setup.seed, setup.non_cooperative);
  } else {
    auto read = io::ReadScenarioFile(file);
    if (!read.ok()) return read.status();
    scenarios = *std::move(read);
    if (scenarios.empty()) return absl::InvalidArgumentError(absl::StrCat(file, ": no scenarios"));
    if (static_cast<int>(scenarios.size()) > setup.episodes) scenarios.resize(setup.episodes);
    DescribeFileScenarios(scenarios, &setup);
    for (const char* ignored : {"agents", "non-cooperative", "seed"}) {
      if (f.IsSet(ignored)) {
        std::fprintf(stderr, "uavcr-train eval: --%s is ignored with --scenarios\n", ignored);
      }
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<report::PolicyResult> results;
  // Each resolver beside its shielded twin ("dgn", "dgn+shield", ...); none unshielded.
  for (const std::shared_ptr<const Policy>& p :
       {model->policy, std::shared_ptr<const Policy>(MakeBaselinePolicy("mvp", sim.separation)),
        std::shared_ptr<const Policy>(MakeBaselinePolicy("mvp_continuous", sim.separation))}) {
    for (report::PolicyResult& r : EvaluateWithShield(p, scenarios, sim)) results.push_back(r);
  }
  results.push_back(EvaluatePolicy(*MakeBaselinePolicy("none", sim.separation), scenarios, sim));
  if (baseline_lookahead > 0) {
    SimOptions b = sim;
    b.separation.lookahead_s = baseline_lookahead;
    for (const char* name : {"mvp", "mvp_continuous"}) {
      std::unique_ptr<Policy> p = MakeBaselinePolicy(name, b.separation);
      report::PolicyResult r = EvaluatePolicy(*p, scenarios, b);
      r.policy = absl::StrFormat("%s_la%gs", name, baseline_lookahead);
      results.push_back(r);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("model %s/%lld (%s features, look-ahead %g s)\n", model->info.name().c_str(),
              static_cast<long long>(model->info.version()), model->info.feature_set().c_str(),
              sim.separation.lookahead_s);
  report::EvalReport report;
  report.agents = setup.agents;
  report.episodes = setup.episodes;
  report.seed = setup.seed;
  report.non_cooperative = setup.non_cooperative;
  report.scenarios = file.empty() ? "generated" : file;
  report.policies = results;
  std::fputs(report::FormatEvalTable({report}).c_str(), stdout);
  std::printf("(%zu policies x %d episodes of %s in %.2f s)\n", results.size(), setup.episodes,
              file.empty() ? "generated scenarios" : file.c_str(), wall);
  if (!f.Str("svg").empty()) {
    if (auto st = WriteEpisodeSvgs(*model->policy, scenarios, sim, f); !st.ok()) return st;
  }
  if (!f.Str("json").empty()) {
    return io::WriteTextFile(f.Str("json"), report::EvalReportsJson({report}));
  }
  return absl::OkStatus();
}

}  // namespace uavcr::trainer
