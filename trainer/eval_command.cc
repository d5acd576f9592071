#include "trainer/eval_command.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/mvp.h"
#include "io/scenario_file.h"
#include "io/text_file.h"
#include "model/model_store.h"
#include "report/episode_svg.h"
#include "report/summary.h"
#include "trainer/evaluation.h"

namespace uavcr::trainer {
namespace {

using E = EvalCommandOptions;

absl::Status CheckEval(const cli::ParseContext& context, E& o) {
  if (o.model_dir.empty()) return absl::InvalidArgumentError("--model DIR is required");
  if (!o.scenarios_path.empty()) {
    o.ignored = context.GivenAmong({"agents", "non-cooperative", "seed"});
    return absl::OkStatus();
  }
  if (o.agents < 2) {
    return absl::InvalidArgumentError(absl::StrCat("--agents=", o.agents, " is below 2"));
  }
  if (o.non_cooperative < 0 || o.non_cooperative >= o.agents) {
    return absl::InvalidArgumentError(
        absl::StrCat("--non-cooperative=", o.non_cooperative, " must be in [0, --agents)"));
  }
  return absl::OkStatus();
}

cli::FlagTable<E> MakeEvalFlags() {
  cli::FlagTable<E> t("uavcr-train eval",
                      "uavcr-train eval: greedy evaluation of a model version against mvp,\n"
                      "mvp_continuous and none on the same held-out scenarios.");
  t.String("model", "DIR", "model version directory (<root>/<name>/<version>); required",
           &E::model_dir)
      .Int("agents", "K", "UAVs per scenario", &E::agents)
      .Int("episodes", "E", "held-out scenarios (with --scenarios: at most this many)",
           &E::episodes, {.lo = 1})
      .Int("seed", "S", "evaluation seed (evaluation seed domain: never a training seed)", &E::seed)
      .Int("non-cooperative", "K", "UAVs of each scenario that take no advice", &E::non_cooperative)
      .Double("lookahead", "SECONDS", "look-ahead of the conflict graph, seconds", &E::lookahead_s)
      .DefaultMeans("(the model's)")
      .Double("baseline-lookahead", "SECONDS",
              "also run mvp at this look-ahead, reported as mvp_la<S>s", &E::baseline_lookahead_s)
      .DefaultMeans("(no)")
      .String("scenarios", "FILE",
              "evaluate on the scenarios of this file (JSON of uavcr.v1.ScenarioSet, as "
              "`uavcr-sim scenarios` writes it) instead of generated ones",
              &E::scenarios_path)
      .String("json", "FILE", "write the figures as JSON to FILE", &E::json_path)
      .String("svg", "DIR", "draw the model's episodes, one SVG each, into DIR", &E::svg_dir)
      .Int("svg-episodes", "N", "how many episodes --svg draws (the first ones)", &E::svg_episodes)
      .Finally(CheckEval);
  return t;
}

// The same pictures as `uavcr-sim fly --svg`, flown in process.
absl::Status WriteEpisodeSvgs(const Policy& policy, const std::vector<Scenario>& scenarios,
                              const SimOptions& sim, const E& o, std::ostream& out) {
  std::error_code ec;
  std::filesystem::create_directories(o.svg_dir, ec);
  if (ec) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot create ", o.svg_dir, ": ", ec.message()));
  }
  const size_t n = std::min(scenarios.size(), static_cast<size_t>(std::max(0, o.svg_episodes)));
  for (size_t e = 0; e < n; ++e) {
    report::EpisodeSvgOptions svg;
    const std::string name =
        scenarios[e].name.empty() ? absl::StrCat("eval seed ", o.seed) : scenarios[e].name;
    svg.title = absl::StrCat(name, " - episode ", e, " (", policy.Name(), ")");
    svg.separation = sim.separation;
    svg.episode_length_s = sim.episode_length_s;
    const EpisodeResult result = RunEpisode(scenarios[e].traffic, policy, sim, /*keep_trace=*/true);
    const std::string path = absl::StrFormat("%s/episode_%04d.svg", o.svg_dir, e);
    if (auto st = io::WriteTextFile(path, report::RenderEpisodeSvg(result, svg)); !st.ok()) {
      return st;
    }
  }
  out << "wrote " << n << " SVG files to " << o.svg_dir << "\n";
  return absl::OkStatus();
}

// What the report says of a file's scenarios: their count, the largest UAV count, and the
// non-cooperative UAVs of the scenario that has most of them (a file may mix sizes, unlike
// a generated set).
void DescribeFileScenarios(const std::vector<Scenario>& scenarios, EvalSetup* setup) {
  setup->episodes = static_cast<int>(scenarios.size());
  setup->agents = 0;
  setup->non_cooperative = 0;
  for (const Scenario& s : scenarios) {
    setup->agents = std::max(setup->agents, s.traffic.size());
    setup->non_cooperative = std::max(setup->non_cooperative, s.traffic.non_cooperative());
  }
}

// The scenarios to evaluate on, and what the report says of them.
absl::StatusOr<std::vector<Scenario>> EvalScenarioSet(const E& o, EvalSetup* setup) {
  setup->agents = o.agents;
  setup->episodes = o.episodes;
  setup->seed = o.seed;
  setup->non_cooperative = o.non_cooperative;
  if (o.scenarios_path.empty()) {
    return EvalScenarios(setup->agents, setup->episodes, setup->seed, setup->non_cooperative);
  }
  auto scenarios = io::ReadScenarioFile(o.scenarios_path);
  if (!scenarios.ok()) return scenarios.status();
  if (scenarios->empty()) {
    return absl::InvalidArgumentError(absl::StrCat(o.scenarios_path, ": no scenarios"));
  }
  if (static_cast<int>(scenarios->size()) > o.episodes) scenarios->resize(o.episodes);
  DescribeFileScenarios(*scenarios, setup);
  return scenarios;
}

// The model, then every baseline, on the same scenarios.
std::vector<report::PolicyResult> EvaluateAll(const Policy& model,
                                              const std::vector<Scenario>& scenarios,
                                              const SimOptions& sim, double baseline_lookahead_s) {
  std::vector<report::PolicyResult> results;
  results.push_back(EvaluatePolicy(model, scenarios, sim));
  for (const char* name : {"mvp", "mvp_continuous", "none"}) {
    std::unique_ptr<Policy> p = MakeBaselinePolicy(name, sim.separation);
    results.push_back(EvaluatePolicy(*p, scenarios, sim));
  }
  if (baseline_lookahead_s > 0) {
    SimOptions b = sim;
    b.separation.lookahead_s = baseline_lookahead_s;
    for (const char* name : {"mvp", "mvp_continuous"}) {
      std::unique_ptr<Policy> p = MakeBaselinePolicy(name, b.separation);
      report::PolicyResult r = EvaluatePolicy(*p, scenarios, b);
      r.policy = absl::StrFormat("%s_la%gs", name, baseline_lookahead_s);
      results.push_back(r);
    }
  }
  return results;
}

absl::Status Evaluate(const E& o, std::ostream& out) {
  auto model = model::LoadModel(o.model_dir);
  if (!model.ok()) return model.status();
  SimOptions sim;
  sim.separation.radius_m = model->info.radius_m();
  sim.separation.half_height_m = model->info.half_height_m();
  sim.separation.lookahead_s = o.lookahead_s > 0 ? o.lookahead_s : model->info.lookahead_s();
  EvalSetup setup;
  auto scenarios = EvalScenarioSet(o, &setup);
  if (!scenarios.ok()) return scenarios.status();

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<report::PolicyResult> results =
      EvaluateAll(*model->policy, *scenarios, sim, o.baseline_lookahead_s);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out << absl::StrFormat("model %s/%d (%s features, look-ahead %g s)\n", model->info.name(),
                         model->info.version(), model->info.feature_set(),
                         sim.separation.lookahead_s);
  const bool generated = o.scenarios_path.empty();
  report::EvalReport report;
  report.agents = setup.agents;
  report.episodes = setup.episodes;
  report.seed = setup.seed;
  report.non_cooperative = setup.non_cooperative;
  report.scenarios = generated ? "generated" : o.scenarios_path;
  report.policies = results;
  out << report::FormatEvalTable({report});
  out << absl::StrFormat("(%d policies x %d episodes of %s in %.2f s)\n", results.size(),
                         setup.episodes, generated ? "generated scenarios" : o.scenarios_path,
                         wall);
  if (!o.svg_dir.empty()) {
    if (auto st = WriteEpisodeSvgs(*model->policy, *scenarios, sim, o, out); !st.ok()) return st;
  }
  if (!o.json_path.empty()) {
    return io::WriteTextFile(o.json_path, report::EvalReportsJson({report}));
  }
  return absl::OkStatus();
}

}  // namespace

const cli::FlagTable<EvalCommandOptions>& EvalFlags() {
  static const auto* table = new cli::FlagTable<E>(MakeEvalFlags());
  return *table;
}

int RunEvalCommand(const EvalCommandOptions& options, std::ostream& out, std::ostream& err) {
  for (const std::string& flag : options.ignored) {
    err << "uavcr-train eval: --" << flag << " is ignored with --scenarios\n";
  }
  if (absl::Status status = Evaluate(options, out); !status.ok()) {
    err << "uavcr-train eval: " << status.ToString() << "\n";
    return cli::kExitFailed;
  }
  return cli::kExitOk;
}

int EvalCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Main(EvalFlags(), argc, argv, 1, out, err, RunEvalCommand);
}

}  // namespace uavcr::trainer
