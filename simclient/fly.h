// Closed-loop episodes through the service (`uavcr-sim fly`): the core Simulator flies the
// traffic with core/episode.h's RunEpisode, exactly the loop of the trainer's in-process
// evaluation, and the decide step is a GetAdvisories call: the traffic becomes a snapshot
// (WGS84, true tracks, frame_origin = the simulator's origin so the server computes in the
// same frame), and the advisories become a Decision by UAV id (traffic_mapping.h). The
// separation options are left unset, so the service applies the active model's standard;
// the simulator takes the standard the service reports it applied (ProbeSeparation).
//
// Scenarios come from GenerateScenario(ScenarioParams{target = agents, non_cooperative},
// ScenarioSeed(SeedDomain::kEval, seed, i)) for episode i, the seeding of
// `uavcr-train eval`, or from a scenario file.
#ifndef UAVCR_SIMCLIENT_FLY_H_
#define UAVCR_SIMCLIENT_FLY_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/episode.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "report/json_writer.h"
#include "simclient/latency_histogram.h"
#include "uavcr/v1/advisory_service.grpc.pb.h"

namespace uavcr::sim {

struct RemoteOptions {
  std::string policy;        // RequestOptions.policy: "" = the active model
  double deadline_s = 10.0;  // per GetAdvisories call
  bool omit_graph = false;   // false: the reply's conflicts are compared with the local graph
  // RequestOptions.shield: off unless asked, so that a policy name flies unshielded whatever
  // the server's default (shield_option.h).
  v1::ShieldMode shield = v1::SHIELD_MODE_OFF;
  // RequestOptions.resume: resumption on unless turned off (`fly --resume off`).
  v1::ResumeMode resume = v1::RESUME_MODE_ON;
};

// A DecideFn backed by the service. Not thread-safe (one per episode loop).
class RemoteDecider {
 public:
  RemoteDecider(std::shared_ptr<grpc::Channel> channel, RemoteOptions options);

  // The separation standard the service applies to `traffic` (one GetAdvisories call);
  // NMAC radii keep their defaults.
  absl::StatusOr<SeparationParams> ProbeSeparation(const Traffic& traffic);

  // One decision; on failure returns HoldAll and keeps the first error in status().
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic);
  DecideFn AsDecideFn() {
    return [this](const ConflictGraph& g, const Traffic& t) { return Decide(g, t); };
  }

  const absl::Status& status() const { return status_; }
  int64_t requests() const { return requests_; }
  // Decisions where the reply's conflict count differed from the local graph's edges
  // (a different frame or standard on the two sides).
  int64_t graph_mismatches() const { return graph_mismatches_; }
  const LatencyHistogram& latency() const { return latency_; }
  // By DecidedBy (shield_option.h): "dgn", "mvp+shield", ...
  const std::map<std::string, int64_t>& policies() const { return policies_; }
  const std::map<int64_t, int64_t>& versions() const { return versions_; }
  // The action names the advisories gave, by action index (LEFT, NONE, RIGHT, then what
  // advisories named: a model with its own action set names every action it sends).
  std::vector<std::string> ActionNames() const;

 private:
  absl::StatusOr<v1::GetAdvisoriesResponse> Call(const Traffic& traffic);

  std::unique_ptr<v1::ResolutionAdvisory::Stub> stub_;
  RemoteOptions options_;
  absl::Status status_;
  int64_t requests_ = 0;
  int64_t graph_mismatches_ = 0;
  LatencyHistogram latency_;
  std::map<std::string, int64_t> policies_;
  std::map<int64_t, int64_t> versions_;
  std::vector<std::string> action_names_;
};

// Counts conflicts while a DecideFn decides: every decision's conflict pairs, and the pairs
// that were not in conflict at the previous decision ("new" conflicts).
class ConflictCounter {
 public:
  explicit ConflictCounter(DecideFn inner) : inner_(std::move(inner)) {}
  Decision operator()(const ConflictGraph& graph, const Traffic& traffic);
  void Reset() { previous_.clear(); }

  int64_t decisions = 0;
  int64_t conflict_pairs = 0;  // summed over decisions
  int64_t new_conflicts = 0;
  int64_t los_pairs = 0;  // pairs in LoS at decision times, summed

 private:
  DecideFn inner_;
  std::set<std::pair<int, int>> previous_;
};

struct FlyRun {
  std::string label;                    // "service:mvp", "none", ...
  std::vector<EpisodeResult> episodes;  // traces only when asked
  Summary summary;
  double sim_minutes = 0.0;  // simulated time over all episodes
  int64_t decisions = 0;
  int64_t conflict_pairs = 0;
  int64_t new_conflicts = 0;
  double wall_time_s = 0.0;
  double conflicts_per_minute() const { return sim_minutes > 0 ? new_conflicts / sim_minutes : 0; }
};

struct EpisodeLoopOptions {
  SimOptions sim{};
  bool keep_traces = false;
  std::ostream* progress = nullptr;  // a line every few episodes
  std::string label;
};

// Flies each traffic for one episode with `decide`, aggregating the figures. Stops at the
// first episode after which `failed()` returns a non-OK status, and returns it.
absl::StatusOr<FlyRun> FlyEpisodes(const std::vector<Traffic>& initial, const DecideFn& decide,
                                   const EpisodeLoopOptions& options,
                                   const std::function<absl::Status()>& failed = nullptr);

// "label  agents  episodes  solved_rate ..." rows.
std::string FormatFlyTable(const std::vector<const FlyRun*>& runs, int agents, bool city);
// The figures of one run as JSON fields of the current object: the summary's
// (report::WriteSummaryFields: solved_rate, los_per_episode, ..., min_separation_m,
// shield_overrides, unresolvable_components, the route figures resumes, advised_uavs,
// back_on_route_rate, time_to_route_s, extra_path_fraction, final_abs_deviation_deg; null
// when undefined), then the run's (decisions, sim_minutes, new_conflicts, ...).
void WriteFiguresJson(const FlyRun& run, report::JsonWriter* json);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_FLY_H_
