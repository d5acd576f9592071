#include "server/pipeline.h"

#include <chrono>
#include <exception>
#include <new>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/conflict_graph.h"
#include "core/dgn_eigen.h"
#include "core/geodesy.h"
#include "core/mvp.h"
#include "core/resume.h"
#include "server/convert.h"
#include "server/log.h"
#include "server/proto_time.h"
#include "server/shield_stage.h"

namespace uavcr::server {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The snapshot checked and in the local frame.
struct Prepared {
  LocalFrame frame;
  Traffic traffic;
  absl::Time snapshot_time;
};

absl::StatusOr<Prepared> Prepare(const uavcr::v1::TrafficSnapshot& snapshot,
                                 const uavcr::v1::RequestOptions& options,
                                 const ValidationLimits& limits, absl::Time now) {
  if (absl::Status s = ValidateOptions(options, limits); !s.ok()) return s;
  if (absl::Status s = ValidateSnapshot(snapshot, limits, now); !s.ok()) return s;
  const GeoPoint origin = ResolveFrameOrigin(snapshot, options);
  if (absl::Status s = ValidateExtent(snapshot, origin, limits); !s.ok()) return s;
  Prepared p{LocalFrame(origin), Traffic{}, SnapshotTime(snapshot, now)};
  absl::StatusOr<Traffic> traffic = SnapshotToTraffic(snapshot, p.frame, p.snapshot_time);
  if (!traffic.ok()) return traffic.status();
  p.traffic = *std::move(traffic);
  return p;
}

absl::Status CancelledBefore(const char* stage) {
  return absl::CancelledError(
      absl::StrCat("request cancelled (or past its deadline) before the ", stage, " stage"));
}

// Both response types carry the standard actually applied under the same field names.
template <typename Response>
void SetApplied(const SeparationParams& sep, Response* r) {
  r->set_radius_m(sep.radius_m);
  r->set_half_height_m(sep.half_height_m);
  r->set_lookahead_s(sep.lookahead_s);
}

// Runs `body`, turning an exception into a status: the server never dies of one request.
template <typename F>
absl::Status Guarded(std::string_view method, F&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    LogError("request_failed").Kv("method", method).Kv("error", "out of memory");
    return absl::ResourceExhaustedError("out of memory while processing the snapshot");
  } catch (const std::exception& e) {
    LogError("request_failed").Kv("method", method).Kv("error", e.what());
    return absl::InternalError(absl::StrCat("internal error: ", e.what()));
  }
}

// Whether a request is resumed: RequestOptions.resume when set, else the server's default.
bool ResumeOn(uavcr::v1::ResumeMode requested, bool server_default) {
  switch (requested) {
    case uavcr::v1::RESUME_MODE_ON:
      return true;
    case uavcr::v1::RESUME_MODE_OFF:
      return false;
    default:
      return server_default;
  }
}

}  // namespace

absl::StatusOr<PolicyChoice> ChoosePolicy(std::string_view requested,
                                          std::shared_ptr<const ServableModel> model,
                                          FallbackPolicy fallback,
                                          const BaselinePolicies& server_baselines) {
  PolicyChoice c;
  if (requested.empty() || requested == kDgnPolicyName) {
    if (model) {
      if (model->policy == nullptr || model->shielded_policy == nullptr) {
        return absl::InternalError(absl::StrCat("model ", model->id.ToString(),
                                                " was loaded without its policy or its shield"));
      }
      c.policy = model->policy.get();
      c.name = c.policy->Name();
      c.defaults = model->separation;
      c.shielded = model->shielded_policy;
      c.model = std::move(model);
      return c;
    }
    if (!requested.empty()) {
      return absl::UnavailableError("no DGN model is active (policy \"dgn\" was asked for)");
    }
    switch (fallback) {
      case FallbackPolicy::kUnavailable:
        return absl::UnavailableError(
            "no model is active and the server's fallback policy is \"unavailable\"");
      case FallbackPolicy::kMvp:
        c.policy = server_baselines.Get(kMvpPolicyName);
        break;
      case FallbackPolicy::kNone:
        c.policy = server_baselines.Get(kNonePolicyName);
        break;
    }
    c.name = c.policy->Name();
    c.shielded = server_baselines.GetShielded(c.name);
    c.fallback = true;
    return c;  // core's default standard
  }
  // A baseline by name, with the active model's separation standard and action set when
  // there is one.
  const BaselinePolicies& baselines =
      model && model->baselines ? *model->baselines : server_baselines;
  c.policy = baselines.Get(requested);
  if (c.policy == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown policy \"", std::string(requested), "\""));
  }
  c.name = c.policy->Name();
  c.shielded = baselines.GetShielded(c.name);
  if (model) c.defaults = model->separation;
  c.model = std::move(model);
  return c;
}

AdvisoryPipeline::AdvisoryPipeline(Options options, const ModelRegistry* registry, Metrics* metrics)
    : options_(std::move(options)), registry_(registry), metrics_(metrics) {
  if (options_.shield_threads > 1) {
    shield_pool_ = std::make_unique<ForkJoinPool>(options_.shield_threads);
    shield_runner_ = shield_pool_->Runner();
  }
}

absl::Time AdvisoryPipeline::Now() const { return options_.clock ? options_.clock() : absl::Now(); }

absl::Status AdvisoryPipeline::Advise(const uavcr::v1::GetAdvisoriesRequest& request,
                                      absl::FunctionRef<bool()> cancelled,
                                      uavcr::v1::GetAdvisoriesResponse* response) const {
  return Guarded("Advise", [&] { return AdviseImpl(request, cancelled, response); });
}

absl::Status AdvisoryPipeline::Detect(const uavcr::v1::DetectConflictsRequest& request,
                                      absl::FunctionRef<bool()> cancelled,
                                      uavcr::v1::DetectConflictsResponse* response) const {
  return Guarded("Detect", [&] { return DetectImpl(request, cancelled, response); });
}

absl::Status AdvisoryPipeline::AdviseImpl(const uavcr::v1::GetAdvisoriesRequest& request,
                                          absl::FunctionRef<bool()> cancelled,
                                          uavcr::v1::GetAdvisoriesResponse* response) const {
  const Clock::time_point t0 = Clock::now();
  const uavcr::v1::RequestOptions& options = request.options();
  absl::StatusOr<Prepared> prepared = Prepare(request.snapshot(), options, options_.limits, Now());
  if (!prepared.ok()) return prepared.status();
  absl::StatusOr<PolicyChoice> choice =
      ChoosePolicy(options.policy(), registry_ != nullptr ? registry_->Active() : nullptr,
                   options_.fallback, server_baselines_);
  if (!choice.ok()) return choice.status();
  const SeparationParams sep = ResolveSeparation(choice->defaults, options);
  if (absl::Status s = ValidatePairBudget(prepared->traffic, sep, options_.limits); !s.ok()) {
    return s;
  }
  const double validate_s = Since(t0);
  if (cancelled()) return CancelledBefore("detect");

  const Clock::time_point t1 = Clock::now();
  const Traffic& traffic = prepared->traffic;
  const ConflictGraph graph = BuildConflictGraph(traffic, sep);
  const std::vector<CompoundConflict> compounds = FindCompoundConflicts(graph);
  const double detect_s = Since(t1);
  if (cancelled()) return CancelledBefore("policy");

  const bool shield_on = ShieldOn(options.shield(), options_.shield);
  // The graph carries `sep`: a baseline resolves for an overridden standard as it is.
  const Policy* policy = choice->policy;
  const ShieldPolicy* shield = shield_on ? choice->shielded.get() : nullptr;
  absl::StatusOr<StagedDecision> staged =
      DecideInStages(*policy, shield, choice->name, graph, traffic,
                     shield_pool_ != nullptr ? &shield_runner_ : nullptr);
  if (!staged.ok()) return staged.status();
  const bool resume_on = ResumeOn(options.resume(), options_.resume);
  double resume_s = 0.0;
  if (resume_on) {
    const Clock::time_point t2 = Clock::now();
    staged->decision = ApplyResumption(graph, traffic, std::move(staged->decision));
    resume_s = Since(t2);
  }
  const Decision& decision = staged->decision;
  const int resumes = CountResumes(decision);

  const bool graph_out = !options.omit_graph();
  response->set_request_id(request.request_id());
  ToProtoTime(prepared->snapshot_time, response->mutable_time());
  DecisionToProto(request.snapshot(), traffic, prepared->frame, graph, decision,
                  policy->continuous(), graph_out, response->mutable_advisories(),
                  policy->actions());
  if (graph_out) {
    ConflictsToProto(traffic, graph, response->mutable_conflicts());
    CompoundConflictsToProto(traffic, compounds, response->mutable_compound_conflicts());
  }
  uavcr::v1::DecisionSource* source = response->mutable_source();
  source->set_policy(choice->name);
  source->set_fallback(choice->fallback);
  source->set_shield(shield != nullptr);
  const ActionSet& actions = policy->actions();
  for (int a = 0; a < actions.size(); ++a) source->add_action_names(std::string(actions.Name(a)));
  response->set_unresolvable_components(decision.unresolvable_components);
  response->set_resumes(resumes);
  if (choice->model) {
    source->set_model_name(choice->model->id.name);
    source->set_model_version(choice->model->id.version);
  }
  SetApplied(sep, response);
  uavcr::v1::ServerTiming* timing = response->mutable_timing();
  timing->set_validate_s(validate_s);
  timing->set_detect_s(detect_s);
  timing->set_policy_s(staged->policy_s);
  timing->set_shield_s(staged->shield_s);
  timing->set_resume_s(resume_s);
  timing->set_total_s(Since(t0));

  if (metrics_ != nullptr) {
    metrics_->RecordStage(Stage::kValidate, validate_s);
    metrics_->RecordStage(Stage::kDetect, detect_s);
    metrics_->RecordStage(Stage::kPolicy, staged->policy_s);
    if (shield != nullptr) {
      metrics_->RecordShield(staged->shield_s, staged->shield_overrides,
                             decision.unresolvable_components, staged->overlapped);
    }
    metrics_->RecordSnapshot(traffic.size(), static_cast<int>(graph.edges().size()));
    if (choice->fallback) metrics_->IncFallbackDecisions();
    if (resume_on) metrics_->RecordResumes(resumes);
  }
  return absl::OkStatus();
}

absl::Status AdvisoryPipeline::DetectImpl(const uavcr::v1::DetectConflictsRequest& request,
                                          absl::FunctionRef<bool()> cancelled,
                                          uavcr::v1::DetectConflictsResponse* response) const {
  const Clock::time_point t0 = Clock::now();
  const uavcr::v1::RequestOptions& options = request.options();
  absl::StatusOr<Prepared> prepared = Prepare(request.snapshot(), options, options_.limits, Now());
  if (!prepared.ok()) return prepared.status();
  const std::shared_ptr<const ServableModel> model =
      registry_ != nullptr ? registry_->Active() : nullptr;
  const SeparationParams sep =
      ResolveSeparation(model ? model->separation : SeparationParams{}, options);
  if (absl::Status s = ValidatePairBudget(prepared->traffic, sep, options_.limits); !s.ok()) {
    return s;
  }
  const double validate_s = Since(t0);
  if (cancelled()) return CancelledBefore("detect");

  const Clock::time_point t1 = Clock::now();
  const ConflictGraph graph = BuildConflictGraph(prepared->traffic, sep);
  const std::vector<CompoundConflict> compounds = FindCompoundConflicts(graph);
  const double detect_s = Since(t1);

  ConflictsToProto(prepared->traffic, graph, response->mutable_conflicts());
  CompoundConflictsToProto(prepared->traffic, compounds, response->mutable_compound_conflicts());
  SetApplied(sep, response);
  uavcr::v1::ServerTiming* timing = response->mutable_timing();
  timing->set_validate_s(validate_s);
  timing->set_detect_s(detect_s);
  timing->set_total_s(Since(t0));
  if (metrics_ != nullptr) {
    metrics_->RecordStage(Stage::kValidate, validate_s);
    metrics_->RecordStage(Stage::kDetect, detect_s);
    metrics_->RecordSnapshot(prepared->traffic.size(), static_cast<int>(graph.edges().size()));
  }
  return absl::OkStatus();
}

}  // namespace uavcr::server
