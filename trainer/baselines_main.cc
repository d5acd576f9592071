// uavcr-baselines: evaluates the baseline policies (none, mvp, mvp_continuous, and the last two
// wrapped by the verifying shield) on the same
// generated scenarios (paper Algorithm 1, evaluation seed domain) and prints the paper's
// figures (SPEC §9). Core only: no LibTorch.
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/text_file.h"
#include "core/episode.h"
#include "core/mvp.h"
#include "core/scenario.h"
#include "core/shield.h"
#include "report/summary.h"

namespace {

constexpr char kUsage[] = R"(Usage: uavcr-baselines [flags]

Evaluates the baseline resolvers on generated scenarios (paper Algorithm 1; seeds from the
evaluation domain, disjoint from training): every policy flies the same E scenarios for each
agent count. Prints a table on stdout; progress goes to stderr.

Flags:
  --agents LIST           comma-separated UAV counts, each >= 2 (default 3,4)
  --episodes E            scenarios per agent count (default 1000)
  --seed S                base seed of the evaluation scenarios (default 1)
  --non-cooperative C     the last C UAVs of each scenario hold their track (default 0)
  --policies LIST         comma-separated subset of none, mvp, mvp_continuous, each also as
                          NAME+shield (the verifying shield around it); default none, mvp,
                          mvp+shield, mvp_continuous, mvp_continuous+shield
  --json FILE             also write the figures as JSON: one object for one agent count,
                          an array of objects (one per agent count, in order) for several
  --help                  this text
)";

struct Flags {
  std::vector<int> agents = {3, 4};
  int episodes = 1000;
  uint64_t seed = 1;
  int non_cooperative = 0;
  std::vector<std::string> policies = {"none", "mvp", "mvp+shield", "mvp_continuous",
                                       "mvp_continuous+shield"};
  std::string json_path;
};

// "mvp" -> the resolver; "mvp+shield" -> the resolver wrapped by the shield; null for an
// unknown name.
std::shared_ptr<const uavcr::Policy> MakeNamedPolicy(std::string_view name,
                                                     const uavcr::SeparationParams& separation) {
  constexpr std::string_view kSuffix = "+shield";
  const bool shielded =
      name.size() > kSuffix.size() && name.substr(name.size() - kSuffix.size()) == kSuffix;
  std::shared_ptr<const uavcr::Policy> base = uavcr::MakeBaselinePolicy(
      shielded ? name.substr(0, name.size() - kSuffix.size()) : name, separation);
  if (base == nullptr || !shielded) return base;
  return uavcr::MakeShielded(std::move(base), separation);
}

[[noreturn]] void UsageError(const std::string& message) {
  std::cerr << "uavcr-baselines: " << message << "\n(see --help)\n";
  std::exit(2);
}

template <typename T>
T ParseNumber(std::string_view flag, std::string_view text) {
  T value{};
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) {
    UsageError(std::string(flag) + "=\"" + std::string(text) + "\" is not a valid number");
  }
  return value;
}

std::vector<std::string> SplitList(std::string_view text) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const size_t end = comma == std::string_view::npos ? text.size() : comma;
    if (end > start) items.emplace_back(text.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return items;
}

Flags ParseFlags(int argc, char** argv) {
  Flags flags;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      std::exit(0);
    }
    std::string_view value;
    const size_t eq = arg.find('=');
    std::string_view name = arg.substr(0, eq);
    if (eq != std::string_view::npos) {
      value = arg.substr(eq + 1);
    } else {
      if (i + 1 >= argc) UsageError(std::string(arg) + " needs a value");
      value = argv[++i];
    }
    if (name == "--agents") {
      flags.agents.clear();
      for (const std::string& item : SplitList(value)) {
        const int k = ParseNumber<int>(name, item);
        if (k < 2) UsageError("--agents: " + item + " is below 2");
        flags.agents.push_back(k);
      }
      if (flags.agents.empty()) UsageError("--agents is empty");
    } else if (name == "--episodes") {
      flags.episodes = ParseNumber<int>(name, value);
      if (flags.episodes < 1) UsageError("--episodes must be at least 1");
    } else if (name == "--seed") {
      flags.seed = ParseNumber<uint64_t>(name, value);
    } else if (name == "--non-cooperative") {
      flags.non_cooperative = ParseNumber<int>(name, value);
      if (flags.non_cooperative < 0) UsageError("--non-cooperative is negative");
    } else if (name == "--policies") {
      flags.policies = SplitList(value);
      if (flags.policies.empty()) UsageError("--policies is empty");
      for (const std::string& p : flags.policies) {
        if (!MakeNamedPolicy(p, {})) UsageError("--policies: unknown policy \"" + p + "\"");
      }
    } else if (name == "--json") {
      flags.json_path = std::string(value);
    } else {
      UsageError("unknown flag " + std::string(name));
    }
  }
  for (int k : flags.agents) {
    if (flags.non_cooperative > k) {
      UsageError("--non-cooperative=" + std::to_string(flags.non_cooperative) +
                 " exceeds --agents " + std::to_string(k));
    }
  }
  return flags;
}

}  // namespace

int main(int argc, char** argv) {
  const Flags flags = ParseFlags(argc, argv);
  const uavcr::SimOptions sim_options;
  const auto start = std::chrono::steady_clock::now();

  std::vector<uavcr::report::EvalReport> reports;
  for (const int agents : flags.agents) {
    std::vector<uavcr::Scenario> scenarios;
    try {
      scenarios = uavcr::EvalScenarios(agents, flags.episodes, flags.seed, flags.non_cooperative);
    } catch (const std::exception& ex) {
      std::cerr << "uavcr-baselines: scenario generation failed: " << ex.what() << "\n";
      return 1;
    }

    uavcr::report::EvalReport report;
    report.agents = agents;
    report.episodes = flags.episodes;
    report.seed = flags.seed;
    report.non_cooperative = flags.non_cooperative;
    for (const std::string& name : flags.policies) {
      const std::shared_ptr<const uavcr::Policy> policy =
          MakeNamedPolicy(name, sim_options.separation);
      std::vector<uavcr::EpisodeStats> stats;
      stats.reserve(scenarios.size());
      for (size_t e = 0; e < scenarios.size(); ++e) {
        stats.push_back(uavcr::RunEpisode(scenarios[e].traffic, *policy, sim_options).stats);
        if ((e + 1) % 100 == 0 || e + 1 == scenarios.size()) {
          std::cerr << "\r" << agents << " UAVs, " << name << ": " << (e + 1) << "/"
                    << scenarios.size() << " episodes" << std::flush;
        }
      }
      std::cerr << "\n";
      report.policies.push_back({name, uavcr::Summarize(stats)});
    }
    reports.push_back(std::move(report));
  }

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "done in " << seconds << " s\n";
  std::cout << uavcr::report::FormatEvalTable(reports);
  if (!flags.json_path.empty()) {
    const absl::Status status =
        uavcr::io::WriteTextFile(flags.json_path, uavcr::report::EvalReportsJson(reports));
    if (!status.ok()) {
      std::cerr << "uavcr-baselines: " << status.message() << "\n";
      return 1;
    }
    std::cerr << "wrote " << flags.json_path << "\n";
  }
  return 0;
}
