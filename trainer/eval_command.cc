#include "trainer/eval_command.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/dgn_eigen.h"
#include "core/mvp.h"
#include "core/policy_registry.h"
#include "core/resume.h"
#include "core/shield.h"
#include "io/eval_set.h"
#include "io/text_file.h"
#include "model/model_store.h"
#include "report/episode_svg.h"
#include "report/summary.h"
#include "trainer/curriculum.h"
#include "trainer/episode_mix.h"
#include "trainer/evaluation.h"

namespace uavcr::trainer {
namespace {

using E = EvalCommandOptions;

// Flags given (on the command line or by their variable) that the set of --stage or
// --scenarios does not use are usage errors rather than dropped: the first one's refusal
// with the reason, or "" when there is none.
std::string Inapplicable(const cli::ParseContext& context, const E& o) {
  if (!o.stage.empty()) {
    const std::pair<const char*, const char*> unused[] = {
        {"episodes", "the stage's EPISODES is the set's size"},
        {"agents", "the stage's AGENTS (N or LO-HI) gives each episode's UAVs"},
        {"non-cooperative",
         "the stage's fields (K, nc=K or nc-share=P) give its non-cooperative UAVs"}};
    for (const auto& [flag, why] : unused) {
      if (context.given.count(flag) > 0) {
        return absl::StrCat("--", flag, " does not apply with --stage ", o.stage, ": ", why);
      }
    }
  }
  if (!o.scenarios_path.empty()) {
    const std::pair<const char*, const char*> unused[] = {
        {"agents", "each scenario of the file has its own UAVs"},
        {"non-cooperative", "each scenario of the file has its own UAVs"},
        {"seed", "the file's scenarios are not drawn from a seed domain"},
        {"domain", "the file's scenarios are not drawn from a seed domain"}};
    for (const auto& [flag, why] : unused) {
      if (context.given.count(flag) > 0) {
        return absl::StrCat("--", flag, " does not apply with --scenarios: ", why);
      }
    }
  }
  return "";
}

// The rest of the checks are the evaluation set's (io/eval_set.h), made in RunEvalCommand.
absl::Status CheckEval(const cli::ParseContext& context, E& o) {
  if (o.model_dir.empty()) return absl::InvalidArgumentError("--model DIR is required");
  if (!o.scenarios_path.empty() && !o.stage.empty()) {
    return absl::InvalidArgumentError("--scenarios and --stage: give one of them");
  }
  if (const std::string why = Inapplicable(context, o); !why.empty()) {
    return absl::InvalidArgumentError(why);
  }
  return absl::OkStatus();
}

cli::FlagTable<E> MakeEvalFlags() {
  cli::FlagTable<E> t("uavcr-train eval",
                      "uavcr-train eval: greedy evaluation of a model version against mvp,\n"
                      "mvp_continuous and none on the same held-out scenarios.");
  t.String("model", "DIR", "model version directory (<root>/<name>/<version>); required",
           &E::model_dir)
      .Int("agents", "K", "UAVs per scenario (not with --stage or --scenarios)", &E::agents)
      .Int("episodes", "E",
           "held-out scenarios (with --scenarios: at most this many; not with --stage, whose "
           "EPISODES is the set's size)",
           &E::episodes, {.lo = 1})
      .Int("seed", "S",
           "evaluation seed (evaluation seed domain: never a training seed; not with "
           "--scenarios)",
           &E::seed)
      .Enum("domain",
            "seed domain of the generated scenarios: evaluate (the figures to report) or "
            "validate (for choosing hyper-parameters and versions); not with --scenarios",
            &E::domain, {SeedDomain::kEval, SeedDomain::kValidate}, SeedDomainName)
      .Int("non-cooperative", "K",
           "UAVs of each scenario that take no advice (not with --stage or --scenarios)",
           &E::non_cooperative)
      .Double("lookahead", "SECONDS", "look-ahead of the conflict graph, seconds", &E::lookahead_s)
      .DefaultMeans("(the model's)")
      .Double("baseline-lookahead", "SECONDS",
              "also run mvp at this look-ahead, reported as mvp_la<S>s", &E::baseline_lookahead_s)
      .DefaultMeans("(no)")
      .String("stage", "STAGE",
              "evaluate on the episodes of a curriculum stage's mix (uavcr-train train "
              "--curriculum grammar, e.g. 2-10:1000:nc-share=0.3:city=0.5; its episodes the "
              "set's size) instead of --agents UAVs",
              &E::stage)
      .DefaultMeans("(none)")
      .String("scenarios", "FILE",
              "evaluate on the scenarios of this file (JSON of uavcr.v1.ScenarioSet, as "
              "`uavcr-sim scenarios` writes it) instead of generated ones",
              &E::scenarios_path)
      .String("json", "FILE", "write the figures as JSON to FILE", &E::json_path)
      .String("svg", "DIR", "draw the model's episodes, one SVG each, into DIR", &E::svg_dir)
      .Int("svg-episodes", "N", "how many episodes --svg draws (the first ones)", &E::svg_episodes)
      .Enum("resume",
            "hand UAVs whose conflicts are behind them back to their route (every policy; "
            "README \"Routes and resumption\")",
            &E::resume, {true, false}, [](bool on) { return on ? "on" : "off"; })
      .Double("episode-length", "SECONDS",
              "simulated time per episode (the paper's 60 s; longer leaves advised UAVs the "
              "time to come back to their routes)",
              &E::episode_length_s, {.lo = kDecisionIntervalS, .hi = kMaxEpisodeLengthS})
      .Finally(CheckEval);
  return t;
}

// The same pictures as `uavcr-sim fly --svg`, flown in process.
absl::Status WriteEpisodeSvgs(const Policy& policy, const std::vector<Scenario>& scenarios,
                              const SimOptions& sim, const E& o, std::ostream& out) {
  const size_t n = std::min(scenarios.size(), static_cast<size_t>(std::max(0, o.svg_episodes)));
  std::vector<EpisodeResult> flown;
  std::vector<std::string> names;
  for (size_t e = 0; e < n; ++e) {
    flown.push_back(RunEpisode(scenarios[e].traffic, policy, sim, /*keep_trace=*/true));
    names.push_back(scenarios[e].name);
  }
  report::EpisodeSvgOptions svg;
  svg.separation = sim.separation;
  svg.episode_length_s = sim.episode_length_s;
  svg.notes.push_back(o.resume ? "resumption on" : "resumption off");
  svg.action_names = policy.actions().Names();
  const auto files =
      report::RenderEpisodeSvgs(flown, names, svg, " (" + std::string(kDgnPolicyName) + ")");
  if (auto st = io::WriteTextFiles(o.svg_dir, files); !st.ok()) return st;
  out << "wrote " << files.size() << " SVG files to " << o.svg_dir << "\n";
  return absl::OkStatus();
}

// `name` from the registry, followed by resumption when asked (keeping the name, so that
// the figures of one policy with and without it sit under the same key).
std::shared_ptr<const Policy> MakeEvaluated(const PolicyRegistry& policies, std::string_view name,
                                            const SeparationParams& separation, bool resume) {
  std::shared_ptr<const Policy> p = policies.Make(name, separation);
  if (!resume) return p;
  return std::make_shared<ResumePolicy>(std::move(p));
}

report::PolicyResult EvaluateNamed(const PolicyRegistry& policies, std::string_view name,
                                   const SeparationParams& separation,
                                   const std::vector<Scenario>& scenarios, const SimOptions& sim,
                                   bool resume) {
  report::PolicyResult r =
      EvaluatePolicy(*MakeEvaluated(policies, name, separation, resume), scenarios, sim);
  r.policy = std::string(name);
  return r;
}

// The model (registered beside the baselines), then every baseline, on the same scenarios.
// The DGN normalises its features by the model's standard, as the service's does.
std::vector<report::PolicyResult> EvaluateAll(const PolicyRegistry& policies,
                                              const SeparationParams& model_separation,
                                              const std::vector<Scenario>& scenarios,
                                              const SimOptions& sim, double baseline_lookahead_s,
                                              bool resume) {
  std::vector<report::PolicyResult> results;
  // Each resolver beside its shielded twin; none only unshielded.
  for (const char* name : {"dgn", "dgn+shield", "mvp", "mvp+shield", "mvp_continuous",
                           "mvp_continuous+shield", "none"}) {
    results.push_back(EvaluateNamed(policies, name, model_separation, scenarios, sim, resume));
  }
  if (baseline_lookahead_s > 0) {
    SimOptions b = sim;
    b.separation.lookahead_s = baseline_lookahead_s;
    for (const char* name : {kMvpPolicyName, kMvpContinuousPolicyName}) {
      report::PolicyResult r = EvaluateNamed(policies, name, b.separation, scenarios, b, resume);
      r.policy = absl::StrFormat("%s_la%gs", name, baseline_lookahead_s);
      results.push_back(r);
    }
  }
  return results;
}

// What the summary line calls the set.
std::string SetName(const E& o, const io::EvalSet& set) {
  if (!o.scenarios_path.empty()) return set.source;
  const std::string domain = absl::StrCat(" (", SeedDomainName(set.domain), " domain)");
  return o.stage.empty() ? "generated scenarios" + domain : "stage " + o.stage + domain;
}

absl::Status Evaluate(const E& o, const io::EvalSet& set, std::ostream& out) {
  auto model = model::LoadModel(o.model_dir);
  if (!model.ok()) return model.status();
  SimOptions sim;
  sim.episode_length_s = o.episode_length_s;
  sim.separation.radius_m = model->info.radius_m();
  sim.separation.half_height_m = model->info.half_height_m();
  sim.separation.lookahead_s = o.lookahead_s > 0 ? o.lookahead_s : model->info.lookahead_s();
  // The baselines act with the model's action set, so that they are compared on its terms.
  PolicyRegistry policies = PolicyRegistry::BaselinesFor(model->actions);
  policies.Register(kDgnPolicyName, [net = model->net, features = model->feature_set,
                                     actions = model->actions](const SeparationParams& separation) {
    return std::make_unique<DgnPolicy>(net, features, separation, actions);
  });
  RegisterShielded(&policies);

  const std::vector<Scenario>& scenarios = set.scenarios;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<report::PolicyResult> results =
      EvaluateAll(policies, model->separation, scenarios, sim, o.baseline_lookahead_s, o.resume);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out << absl::StrFormat("model %s/%d (%s features, look-ahead %g s, episodes of %g s)\n",
                         model->info.name(), model->info.version(), model->info.feature_set(),
                         sim.separation.lookahead_s, sim.episode_length_s);
  report::EvalReport report = ReportOf(set);
  report.policies = results;
  report.resume = o.resume;
  report.episode_length_s = sim.episode_length_s;
  out << report::FormatEvalTable({report});
  out << absl::StrFormat("(%d policies x %d episodes of %s in %.2f s)\n", results.size(),
                         scenarios.size(), SetName(o, set), wall);
  if (!o.svg_dir.empty()) {
    const auto dgn = MakeEvaluated(policies, kDgnPolicyName, model->separation, o.resume);
    if (auto st = WriteEpisodeSvgs(*dgn, scenarios, sim, o, out); !st.ok()) return st;
  }
  if (!o.json_path.empty()) {
    return io::WriteTextFile(o.json_path, report::EvalReportsJson({report}));
  }
  return absl::OkStatus();
}

// The set of --stage: episodes 0..EPISODES-1 of the stage's mix in --domain. Its agents and
// non_cooperative are the largest of its scenarios', as for a file.
absl::StatusOr<io::EvalSet> StageSet(const E& o) {
  auto stages = ParseCurriculum(o.stage);
  if (!stages.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--stage: ", stages.status().message()));
  }
  if (stages->size() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--stage ", o.stage, ": one stage, not ", stages->size()));
  }
  const Stage& stage = stages->front();
  io::EvalSet set;
  try {
    set.scenarios = StageScenarios(stage, o.domain, o.seed, stage.episodes);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("scenario generation failed: ", e.what()));
  }
  for (const Scenario& s : set.scenarios) {
    set.agents = std::max(set.agents, s.traffic.size());
    set.non_cooperative = std::max(set.non_cooperative, s.traffic.non_cooperative());
  }
  set.source = "generated";
  set.seed = o.seed;
  set.domain = o.domain;
  return set;
}

// The set the flags ask for: a stage's, a file's or generated Algorithm 1 encounters.
absl::StatusOr<io::EvalSet> MakeSet(const E& o) {
  if (!o.stage.empty()) return StageSet(o);
  io::EvalSetSpec spec;
  spec.agents = o.agents;
  spec.episodes = o.episodes;
  spec.seed = o.seed;
  spec.domain = o.domain;
  spec.non_cooperative = o.non_cooperative;
  spec.scenarios_file = o.scenarios_path;
  return io::MakeEvalSet(spec);
}

}  // namespace

const cli::FlagTable<EvalCommandOptions>& EvalFlags() {
  static const auto* table = new cli::FlagTable<E>(MakeEvalFlags());
  return *table;
}

int RunEvalCommand(const EvalCommandOptions& options, std::ostream& out, std::ostream& err) {
  absl::StatusOr<io::EvalSet> set = MakeSet(options);
  // A generated set the rule refuses is a matter of the flags alone.
  if (!set.ok() && options.scenarios_path.empty() && absl::IsInvalidArgument(set.status())) {
    return EvalFlags().UsageError(set.status().message(), err);
  }
  absl::Status status = set.ok() ? Evaluate(options, *set, out) : set.status();
  if (!status.ok()) {
    err << "uavcr-train eval: " << status.ToString() << "\n";
    return cli::kExitFailed;
  }
  return cli::kExitOk;
}

int EvalCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Main(EvalFlags(), argc, argv, 1, out, err, RunEvalCommand);
}

}  // namespace uavcr::trainer
