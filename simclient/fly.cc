#include "simclient/fly.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "io/uav_mapping.h"
#include "report/summary.h"
#include "simclient/shield_option.h"
#include "simclient/traffic_mapping.h"

namespace uavcr::sim {

RemoteDecider::RemoteDecider(std::shared_ptr<grpc::Channel> channel, RemoteOptions options)
    : stub_(v1::ResolutionAdvisory::NewStub(std::move(channel))), options_(std::move(options)) {}

absl::StatusOr<v1::GetAdvisoriesResponse> RemoteDecider::Call(const Traffic& traffic) {
  v1::GetAdvisoriesRequest request;
  io::TrafficToSnapshot(traffic, request.mutable_snapshot());
  request.mutable_options()->set_policy(options_.policy);
  request.mutable_options()->set_omit_graph(options_.omit_graph);
  request.mutable_options()->set_shield(options_.shield);
  request.mutable_options()->set_resume(options_.resume);
  *request.mutable_options()->mutable_frame_origin() = io::GeoToProto(traffic.origin);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::microseconds(static_cast<int64_t>(options_.deadline_s * 1e6)));
  v1::GetAdvisoriesResponse response;
  grpc::Status status = stub_->GetAdvisories(&context, request, &response);
  if (!status.ok()) {
    return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                        absl::StrCat("GetAdvisories with ", traffic.size(),
                                     " UAVs failed: ", status.error_message()));
  }
  return response;
}

absl::StatusOr<SeparationParams> RemoteDecider::ProbeSeparation(const Traffic& traffic) {
  auto response = Call(traffic);
  if (!response.ok()) return response.status();
  if (!(response->radius_m() > 0.0) || !(response->half_height_m() > 0.0) ||
      !(response->lookahead_s() > 0.0)) {
    return absl::FailedPreconditionError(
        absl::StrCat("the service reported no separation standard (radius_m=", response->radius_m(),
                     ", half_height_m=", response->half_height_m(),
                     ", lookahead_s=", response->lookahead_s(), ")"));
  }
  SeparationParams params;
  params.radius_m = response->radius_m();
  params.half_height_m = response->half_height_m();
  params.lookahead_s = response->lookahead_s();
  return params;
}

Decision RemoteDecider::Decide(const ConflictGraph& graph, const Traffic& traffic) {
  if (!status_.ok()) return HoldAll(traffic);
  const auto start = std::chrono::steady_clock::now();
  auto response = Call(traffic);
  latency_.Record(static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start)
          .count()));
  ++requests_;
  if (!response.ok()) {
    status_ = response.status();
    return HoldAll(traffic);
  }
  ++policies_[DecidedBy(response->source())];
  if (response->source().policy() == "dgn") ++versions_[response->source().model_version()];
  if (!options_.omit_graph &&
      response->conflicts_size() != static_cast<int>(graph.edges().size())) {
    ++graph_mismatches_;
  }
  // The whole set, when the service names it (the advisories name only the actions used).
  const auto& set_names = response->source().action_names();
  if (!set_names.empty() && set_names.size() <= kMaxActions) {
    action_names_.assign(set_names.begin(), set_names.end());
  }
  for (const v1::Advisory& a : response->advisories()) {
    const int index = a.action_index();
    if (a.action_name().empty() || index < 0 || index >= kMaxActions) continue;
    if (action_names_.size() <= static_cast<size_t>(index)) action_names_.resize(index + 1);
    action_names_[index] = a.action_name();
  }
  auto decision = DecisionFromResponse(*response, traffic);
  if (!decision.ok()) {
    status_ = decision.status();
    return HoldAll(traffic);
  }
  return *std::move(decision);
}

std::vector<std::string> RemoteDecider::ActionNames() const {
  std::vector<std::string> names = {"LEFT", "NONE", "RIGHT"};
  if (action_names_.size() > names.size()) names.resize(action_names_.size());
  for (size_t a = 0; a < action_names_.size(); ++a) {
    if (!action_names_[a].empty()) names[a] = action_names_[a];
  }
  // An index no advisory named keeps a placeholder, so the counts stay in their places.
  for (size_t a = 0; a < names.size(); ++a) {
    if (names[a].empty()) names[a] = absl::StrCat("ACTION_", a);
  }
  return names;
}

Decision ConflictCounter::operator()(const ConflictGraph& graph, const Traffic& traffic) {
  ++decisions;
  std::set<std::pair<int, int>> now;
  for (const Conflict& c : graph.edges()) {
    now.emplace(c.a, c.b);
    if (previous_.count({c.a, c.b}) == 0) ++new_conflicts;
    if (c.geometry.los) ++los_pairs;
  }
  conflict_pairs += static_cast<int64_t>(now.size());
  previous_ = std::move(now);
  return inner_(graph, traffic);
}

absl::StatusOr<FlyRun> FlyEpisodes(const std::vector<Traffic>& initial, const DecideFn& decide,
                                   const EpisodeLoopOptions& options,
                                   const std::function<absl::Status()>& failed) {
  FlyRun run;
  run.label = options.label;
  ConflictCounter counter(decide);
  const DecideFn counted = [&counter](const ConflictGraph& g, const Traffic& t) {
    return counter(g, t);
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<EpisodeStats> stats;
  const int n = static_cast<int>(initial.size());
  const int every = std::max(1, n / 10);
  for (int i = 0; i < n; ++i) {
    counter.Reset();
    EpisodeResult result = RunEpisode(initial[i], counted, options.sim, options.keep_traces);
    if (failed) {
      if (absl::Status s = failed(); !s.ok()) {
        return absl::Status(s.code(), absl::StrCat("episode ", i, ": ", s.message()));
      }
    }
    stats.push_back(result.stats);
    run.sim_minutes += result.stats.decisions * options.sim.decision_interval_s / 60.0;
    if (!options.keep_traces) {
      result.trace.clear();
      result.final_traffic.uavs.clear();
    }
    run.episodes.push_back(std::move(result));
    if (options.progress != nullptr && ((i + 1) % every == 0 || i + 1 == n)) {
      const Summary s = Summarize(stats);
      *options.progress << absl::StrFormat(
          "[%s] episode %d/%d  solved %.3f  LoS/ep %.3f  NMAC episodes %d  %.1f s\n", run.label,
          i + 1, n, s.solved_rate, s.los_per_episode, s.nmac_episodes,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      options.progress->flush();
    }
  }
  run.summary = Summarize(stats);
  run.decisions = counter.decisions;
  run.conflict_pairs = counter.conflict_pairs;
  run.new_conflicts = counter.new_conflicts;
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

std::string FormatFlyTable(const std::vector<const FlyRun*>& runs, int agents, bool city) {
  std::string out = absl::StrFormat("%-30s %6s %8s %11s %9s %12s %9s %12s %10s %9s", "run", "uavs",
                                    "episodes", "solved_rate", "LoS/ep", "LoS_steps/ep", "NMAC_eps",
                                    "mean_dev_deg", "shield_chg", "unresolv");
  if (city) absl::StrAppend(&out, absl::StrFormat(" %13s %11s", "conflicts/min", "LoS/min"));
  out += "\n";
  for (const FlyRun* r : runs) {
    const Summary& s = r->summary;
    absl::StrAppend(
        &out, absl::StrFormat("%-30s %6d %8d %11.4f %9.4f %12.4f %9d %12.4f %10d %9d", r->label,
                              agents, s.episodes, s.solved_rate, s.los_per_episode,
                              s.los_steps_per_episode, s.nmac_episodes, s.mean_abs_deviation_deg,
                              s.shield_overrides, s.unresolvable_components));
    if (city) {
      const double los_per_min =
          r->sim_minutes > 0 ? s.los_per_episode * s.episodes / r->sim_minutes : 0.0;
      absl::StrAppend(&out,
                      absl::StrFormat(" %13.2f %11.2f", r->conflicts_per_minute(), los_per_min));
    }
    out += "\n";
  }
  return out;
}

void WriteFiguresJson(const FlyRun& run, report::JsonWriter* json) {
  report::JsonWriter& j = *json;
  const Summary& s = run.summary;
  report::WriteSummaryFields(s, &j);
  j.Field("decisions", run.decisions);
  j.Field("sim_minutes", run.sim_minutes);
  j.Field("new_conflicts", run.new_conflicts);
  j.Field("conflicts_per_minute", run.conflicts_per_minute());
  j.Field("conflict_pairs_per_decision",
          run.decisions > 0 ? static_cast<double>(run.conflict_pairs) / run.decisions : 0.0);
  j.Field("los_events_per_minute",
          run.sim_minutes > 0 ? s.los_per_episode * s.episodes / run.sim_minutes : 0.0);
  j.Field("wall_time_s", run.wall_time_s);
}

}  // namespace uavcr::sim
