// uavcr-baselines: evaluates the baseline policies (none, mvp, mvp_continuous, and the last two
// wrapped by the verifying shield) on the same
// generated scenarios (paper Algorithm 1, evaluation seed domain) and prints the paper's
// figures (SPEC §9). Core only: no LibTorch.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "cli/flag_table.h"
#include "core/action_set.h"
#include "core/episode.h"
#include "core/policy_registry.h"
#include "core/shield.h"
#include "io/eval_set.h"
#include "io/text_file.h"
#include "report/summary.h"
#include "trainer/evaluation.h"

namespace uavcr {
namespace {

constexpr char kAbout[] =
    "uavcr-baselines: evaluates the baseline resolvers on generated scenarios (paper\n"
    "Algorithm 1; seeds from the evaluation domain, disjoint from training): every policy\n"
    "flies the same E scenarios for each agent count. Prints a table on stdout; progress goes\n"
    "to stderr.\n";

struct BaselinesOptions {
  std::vector<int> agents = {3, 4};
  int episodes = 1000;
  uint64_t seed = 1;
  int non_cooperative = 0;
  std::vector<std::string> policies = {"none", "mvp", "mvp+shield", "mvp_continuous",
                                       "mvp_continuous+shield"};
  std::string json_path;
  // The actions the baselines and the shield choose from (core/action_set.h).
  const ActionSet* actions = &ActionSet::Paper();
  // Of the conflict graph the policies see; the paper's 8 s by default.
  double lookahead_s = kDefaultLookaheadS;
};

// The baselines with `actions` and each of them wrapped by the verifying shield
// ("mvp+shield", ...).
PolicyRegistry PoliciesFor(const ActionSet& actions) {
  PolicyRegistry registry = PolicyRegistry::BaselinesFor(actions);
  RegisterShielded(&registry);
  return registry;
}

// The names are those of every set.
const PolicyRegistry& Policies() {
  static const PolicyRegistry* const policies = new PolicyRegistry(PoliciesFor(ActionSet::Paper()));
  return *policies;
}

absl::Status SetAgents(absl::string_view text, BaselinesOptions& o) {
  o.agents.clear();
  for (absl::string_view item : absl::StrSplit(text, ',', absl::SkipEmpty())) {
    absl::StatusOr<int64_t> k = cli::ParseInt(item, {.lo = 2});
    if (!k.ok()) return k.status();
    o.agents.push_back(static_cast<int>(*k));
  }
  if (o.agents.empty()) return absl::InvalidArgumentError("is empty");
  return absl::OkStatus();
}

absl::Status SetPolicies(absl::string_view text, BaselinesOptions& o) {
  o.policies = absl::StrSplit(text, ',', absl::SkipEmpty());
  if (o.policies.empty()) return absl::InvalidArgumentError("is empty");
  for (const std::string& p : o.policies) {
    std::string unknown;
    if (!Policies().Make(p, {}, &unknown)) {
      return absl::InvalidArgumentError(unknown);
    }
  }
  return absl::OkStatus();
}

const cli::FlagTable<BaselinesOptions>& BaselinesFlags() {
  static const auto* table = [] {
    auto* t = new cli::FlagTable<BaselinesOptions>("uavcr-baselines", kAbout);
    t->Custom("agents", "LIST", "comma-separated UAV counts, each >= 2", SetAgents,
              [](const BaselinesOptions& o) { return absl::StrJoin(o.agents, ","); })
        .Int("episodes", "E", "scenarios per agent count", &BaselinesOptions::episodes, {.lo = 1})
        .Int("seed", "S", "base seed of the evaluation scenarios", &BaselinesOptions::seed)
        .Int("non-cooperative", "C", "the last C UAVs of each scenario hold their track",
             &BaselinesOptions::non_cooperative, {.lo = 0})
        .Custom("policies", "LIST",
                "comma-separated subset of none, mvp, mvp_continuous, each also as "
                "NAME+shield (the verifying shield around it)",
                SetPolicies,
                [](const BaselinesOptions& o) { return absl::StrJoin(o.policies, ","); })
        .Double("lookahead", "SECONDS",
                "look-ahead of the conflict graph, seconds (> 0; the bundled model's is 20)",
                &BaselinesOptions::lookahead_s, {.lo = 1e-3})
        .Custom(
            "action-set", "NAME",
            "the actions the baselines and the shield choose from (core/action_set.h): paper "
            "(LEFT/NONE/RIGHT 15 deg), turns15_45, paper_speed, paper_climb, turns15_45_speed",
            [](absl::string_view v, BaselinesOptions& o) -> absl::Status {
              const ActionSet* set = ActionSet::Builtin(std::string_view(v.data(), v.size()));
              if (set == nullptr) {
                return absl::InvalidArgumentError(
                    absl::StrCat("--action-set=", v, " is not one of ",
                                 absl::StrJoin(ActionSet::BuiltinNames(), ", ")));
              }
              o.actions = set;
              return absl::OkStatus();
            },
            [](const BaselinesOptions& o) { return std::string(o.actions->BuiltinName()); })
        .String("json", "FILE",
                "also write the figures as JSON: one object for one agent count, an array of "
                "objects (one per agent count, in order) for several",
                &BaselinesOptions::json_path)
        .DefaultMeans("(none)");
    return t;
  }();
  return *table;
}

// The figures of every policy on one evaluation set.
report::EvalReport EvaluateBaselines(const BaselinesOptions& o, const io::EvalSet& set,
                                     std::ostream& err) {
  SimOptions sim_options;
  sim_options.separation.lookahead_s = o.lookahead_s;
  const std::vector<Scenario>& scenarios = set.scenarios;
  report::EvalReport report = trainer::ReportOf(set);
  const PolicyRegistry policies = PoliciesFor(*o.actions);
  for (const std::string& name : o.policies) {
    const std::unique_ptr<Policy> policy = policies.Make(name, sim_options.separation);
    std::vector<EpisodeStats> stats;
    stats.reserve(scenarios.size());
    for (size_t e = 0; e < scenarios.size(); ++e) {
      stats.push_back(RunEpisode(scenarios[e].traffic, *policy, sim_options).stats);
      if ((e + 1) % 100 == 0 || e + 1 == scenarios.size()) {
        err << "\r" << set.agents << " UAVs, " << name << ": " << (e + 1) << "/"
            << scenarios.size() << " episodes" << std::flush;
      }
    }
    err << "\n";
    report.policies.push_back({name, Summarize(stats, policy->actions())});
  }
  return report;
}

int RunBaselines(const BaselinesOptions& o, std::ostream& out, std::ostream& err) {
  const auto start = std::chrono::steady_clock::now();
  // Every agent count's set before any is flown: a count the rule refuses fails at once.
  std::vector<io::EvalSet> sets;
  for (const int agents : o.agents) {
    io::EvalSetSpec spec;
    spec.agents = agents;
    spec.episodes = o.episodes;
    spec.seed = o.seed;
    spec.non_cooperative = o.non_cooperative;
    absl::StatusOr<io::EvalSet> set = io::MakeEvalSet(spec);
    if (!set.ok()) {
      err << "uavcr-baselines: " << set.status().message() << "\n";
      return absl::IsInvalidArgument(set.status()) ? cli::kExitUsage : cli::kExitFailed;
    }
    sets.push_back(*std::move(set));
  }
  std::vector<report::EvalReport> reports;
  for (const io::EvalSet& set : sets) reports.push_back(EvaluateBaselines(o, set, err));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  err << "done in " << seconds << " s\n";
  out << report::FormatEvalTable(reports);
  if (!o.json_path.empty()) {
    if (absl::Status s = io::WriteTextFile(o.json_path, report::EvalReportsJson(reports));
        !s.ok()) {
      err << "uavcr-baselines: " << s.message() << "\n";
      return cli::kExitFailed;
    }
    err << "wrote " << o.json_path << "\n";
  }
  return cli::kExitOk;
}

}  // namespace
}  // namespace uavcr

int main(int argc, char** argv) {
  return uavcr::cli::Main(uavcr::BaselinesFlags(), argc, argv, 1, std::cout, std::cerr,
                          uavcr::RunBaselines);
}
