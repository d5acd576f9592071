// Golden figures: every bundled model version and every baseline flown on one fixed scenario
// file (tests/golden/scenarios.json: Algorithm 1 encounters of 3, 4, 6 and 8 UAVs, and 4
// UAVs of which 1 is non-cooperative), with the results kept in tests/golden/figures.json.
// A change that moves any figure fails here until the file is regenerated on purpose:
//
//   UAVCR_GOLDEN_REGENERATE=1 build/tests/golden_test
//
// and the commit says why the figures moved.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/policy.h"
#include "core/policy_registry.h"
#include "gtest/gtest.h"
#include "io/scenario_file.h"
#include "model/model_store.h"
#include "tests/support/json_lite.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::Json;

const fs::path kGoldenDir = fs::path(UAVCR_SOURCE_DIR) / "tests" / "golden";
const fs::path kModelRoot = fs::path(UAVCR_SOURCE_DIR) / "deploy" / "models";

// Totals over the episodes of one group of scenarios.
struct Figures {
  int episodes = 0;
  int solved = 0;
  int los_events = 0;
  int los_steps = 0;
  int nmac_events = 0;
  int nmac_episodes = 0;
  double min_separation_m = INFINITY;
  double mean_abs_deviation_deg = 0.0;
  std::vector<long> actions;  // advised actions, one count per action of the policy's set
};

// Scenarios grouped by size and non-cooperative count: "4-nc1" is 4 UAVs, 1 non-cooperative.
std::map<std::string, std::vector<Scenario>> Groups(const std::vector<Scenario>& scenarios) {
  std::map<std::string, std::vector<Scenario>> groups;
  for (const Scenario& s : scenarios) {
    const std::string key =
        std::to_string(s.traffic.size()) + "-nc" + std::to_string(s.traffic.non_cooperative());
    groups[key].push_back(s);
  }
  return groups;
}

Figures Fly(const Policy& policy, int num_actions, const std::vector<Scenario>& scenarios,
            const SimOptions& options) {
  Figures f;
  f.actions.assign(static_cast<size_t>(num_actions), 0);
  double deviation_sum = 0.0;
  int deviation_samples = 0;
  for (const Scenario& s : scenarios) {
    const EpisodeStats st = RunEpisode(s.traffic, policy, options).stats;
    ++f.episodes;
    f.solved += st.solved() ? 1 : 0;
    f.los_events += st.los_events;
    f.los_steps += st.los_steps;
    f.nmac_events += st.nmac_events;
    f.nmac_episodes += st.nmac_events > 0 ? 1 : 0;
    f.min_separation_m = std::min(f.min_separation_m, st.min_separation_m);
    deviation_sum += st.deviation_sum_deg;
    deviation_samples += st.deviation_samples;
    for (int a = 0; a < num_actions; ++a) f.actions[a] += st.action_counts[a];
  }
  f.mean_abs_deviation_deg = deviation_samples > 0 ? deviation_sum / deviation_samples : 0.0;
  return f;
}

std::string Number(double x) {
  if (!std::isfinite(x)) return "null";  // no vertically overlapping pair
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

std::string ToJson(const Figures& f) {
  std::ostringstream out;
  out << "{\"episodes\": " << f.episodes << ", \"solved\": " << f.solved
      << ", \"los_events\": " << f.los_events << ", \"los_steps\": " << f.los_steps
      << ", \"nmac_events\": " << f.nmac_events << ", \"nmac_episodes\": " << f.nmac_episodes
      << ", \"min_separation_m\": " << Number(f.min_separation_m)
      << ", \"mean_abs_deviation_deg\": " << Number(f.mean_abs_deviation_deg) << ", \"actions\": [";
  for (size_t a = 0; a < f.actions.size(); ++a) out << (a > 0 ? ", " : "") << f.actions[a];
  out << "]}";
  return out.str();
}

// "<policy>@<model or baseline>/<group>" -> figures, for everything bundled.
std::map<std::string, std::string> ComputeAll() {
  absl::StatusOr<std::vector<Scenario>> scenarios =
      io::ReadScenarioFile((kGoldenDir / "scenarios.json").string());
  EXPECT_TRUE(scenarios.ok()) << scenarios.status();
  if (!scenarios.ok()) return {};
  const auto groups = Groups(*scenarios);
  std::map<std::string, std::string> all;
  for (const char* name : {"none", "mvp", "mvp_continuous"}) {
    const SimOptions options;
    const std::unique_ptr<Policy> policy =
        PolicyRegistry::Baselines().Make(name, options.separation);
    for (const auto& [group, list] : groups) {
      all[std::string(name) + "@baseline/" + group] = ToJson(Fly(*policy, kNumActions, list, options));
    }
  }
  const std::vector<model::ModelVersionRef> versions = model::ScanModelRoot(kModelRoot);
  EXPECT_FALSE(versions.empty()) << "no bundled model under " << kModelRoot;
  for (const model::ModelVersionRef& ref : versions) {
    absl::StatusOr<model::LoadedModel> loaded = model::LoadModel(ref.dir);
    EXPECT_TRUE(loaded.ok()) << loaded.status();
    if (!loaded.ok()) continue;
    SimOptions options;
    options.separation = loaded->separation;
    const std::string model = ref.name + "/" + std::to_string(ref.version);
    for (const auto& [group, list] : groups) {
      all[loaded->policy->Name() + "@" + model + "/" + group] =
          ToJson(Fly(*loaded->policy, loaded->actions.size(), list, options));
    }
  }
  return all;
}

std::string Render(const std::map<std::string, std::string>& all) {
  std::string out = "{\n";
  size_t i = 0;
  for (const auto& [key, value] : all) {
    out += "  \"" + key + "\": " + value + (++i < all.size() ? ",\n" : "\n");
  }
  return out + "}\n";
}

bool Close(const Json& want, const Json& got) {
  if (want.is_null() || got.is_null()) return want.is_null() && got.is_null();
  const double a = want.AsNumber();
  const double b = got.AsNumber();
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a));
}

TEST(GoldenTest, BundledModelsAndBaselinesReproduceTheirFigures) {
  const std::map<std::string, std::string> all = ComputeAll();
  ASSERT_FALSE(all.empty());
  const fs::path path = kGoldenDir / "figures.json";
  if (const char* regen = std::getenv("UAVCR_GOLDEN_REGENERATE"); regen && *regen == '1') {
    std::ofstream(path) << Render(all);
    GTEST_SKIP() << "wrote " << path << ": commit it with the reason the figures moved";
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing " << path << " (UAVCR_GOLDEN_REGENERATE=1 writes it)";
  std::stringstream text;
  text << in.rdbuf();
  const Json golden = Json::Parse(text.str());
  std::map<std::string, bool> seen;
  for (const auto& [key, want] : golden.AsObject()) {
    seen[key] = true;
    const auto it = all.find(key);
    if (it == all.end()) {
      ADD_FAILURE() << key << ": in figures.json but no longer computed";
      continue;
    }
    const Json got = Json::Parse(it->second);
    for (const auto& [field, value] : want.AsObject()) {
      if (value.type() == Json::Type::kArray) {
        EXPECT_EQ(value.size(), got[field].size()) << key << " " << field;
        for (size_t i = 0; i < value.size() && i < got[field].size(); ++i) {
          EXPECT_TRUE(Close(value[i], got[field][i])) << key << " " << field << "[" << i << "]";
        }
      } else {
        EXPECT_TRUE(Close(value, got[field]))
            << key << " " << field << ": golden " << (value.is_null() ? -1 : value.AsNumber())
            << ", now " << (got[field].is_null() ? -1 : got[field].AsNumber());
      }
    }
  }
  for (const auto& [key, value] : all) {
    EXPECT_TRUE(seen.count(key)) << key << ": computed but not in figures.json: " << value;
  }
}

}  // namespace
}  // namespace uavcr
