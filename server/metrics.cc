#include "server/metrics.h"

#include <prometheus/text_serializer.h>

#include <string>

namespace uavcr::server {
namespace {

// Latency buckets, seconds: 100 us (a small snapshot) to 1 s (the largest allowed).
const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  static const auto* b = new prometheus::Histogram::BucketBoundaries{
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0};
  return *b;
}
// UAVs per snapshot: powers of two up to the default --max-uavs.
const prometheus::Histogram::BucketBoundaries& UavBuckets() {
  static const auto* b = new prometheus::Histogram::BucketBoundaries{
      1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768};
  return *b;
}
// Conflicts per snapshot: 0 (the common case) then powers of two.
const prometheus::Histogram::BucketBoundaries& ConflictBuckets() {
  static const auto* b = new prometheus::Histogram::BucketBoundaries{
      0, 1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 4096, 16384, 65536};
  return *b;
}

}  // namespace

std::string_view MethodName(Method method) {
  switch (method) {
    case Method::kGetAdvisories:
      return "GetAdvisories";
    case Method::kStreamAdvisories:
      return "StreamAdvisories";
    case Method::kDetectConflicts:
      return "DetectConflicts";
  }
  return "unknown";
}

std::string_view StageName(Stage stage) {
  switch (stage) {
    case Stage::kValidate:
      return "validate";
    case Stage::kDetect:
      return "detect";
    case Stage::kPolicy:
      return "policy";
    case Stage::kShield:
      return "shield";
  }
  return "unknown";
}

Metrics::Metrics(std::shared_ptr<prometheus::Registry> registry)
    : registry_(registry ? std::move(registry) : std::make_shared<prometheus::Registry>()) {
  auto& requests = prometheus::BuildCounter()
                       .Name(std::string(kMetricRequests))
                       .Help(
                           "Requests answered, by RPC method and gRPC status code (a stream "
                           "counts every message it answers).")
                       .Register(*registry_);
  auto& duration = prometheus::BuildHistogram()
                       .Name(std::string(kMetricRequestDuration))
                       .Help("Server-side time of one request (one stream message), seconds.")
                       .Register(*registry_);
  for (int m = 0; m < kNumMethods; ++m) {
    const std::string method(MethodName(static_cast<Method>(m)));
    for (int c = 0; c < kNumStatusCodes; ++c) {
      requests_[m][c] =
          &requests.Add({{"method", method},
                         {"code", std::string(StatusCodeName(static_cast<grpc::StatusCode>(c)))}});
    }
    request_duration_[m] = &duration.Add({{"method", method}}, LatencyBuckets());
  }
  auto& stages = prometheus::BuildHistogram()
                     .Name(std::string(kMetricStageDuration))
                     .Help(
                         "Time of one pipeline stage of a request, seconds: validate "
                         "(checks and projection), detect (conflict graph and compound "
                         "conflicts), policy (the decision), shield (the verifying shield's "
                         "check of the decision, shielded requests only).")
                     .Register(*registry_);
  for (int s = 0; s < kNumStages; ++s) {
    stage_duration_[s] =
        &stages.Add({{"stage", std::string(StageName(static_cast<Stage>(s)))}}, LatencyBuckets());
  }
  snapshot_uavs_ = &prometheus::BuildHistogram()
                        .Name(std::string(kMetricSnapshotUavs))
                        .Help("UAVs per accepted snapshot.")
                        .Register(*registry_)
                        .Add({}, UavBuckets());
  snapshot_conflicts_ = &prometheus::BuildHistogram()
                             .Name(std::string(kMetricSnapshotConflicts))
                             .Help("Pairwise conflicts detected per accepted snapshot.")
                             .Register(*registry_)
                             .Add({}, ConflictBuckets());
  model_info_family_ = &prometheus::BuildGauge()
                            .Name(std::string(kMetricModelInfo))
                            .Help("The active model: 1 for its name and version.")
                            .Register(*registry_);
  model_swaps_ = &prometheus::BuildCounter()
                      .Name(std::string(kMetricModelSwaps))
                      .Help("Changes of the active model, the first activation included.")
                      .Register(*registry_)
                      .Add({});
  refused_loads_ = &prometheus::BuildCounter()
                        .Name(std::string(kMetricRefusedLoads))
                        .Help("Model versions refused by load, validation or warm-up.")
                        .Register(*registry_)
                        .Add({});
  fallback_decisions_ = &prometheus::BuildCounter()
                             .Name(std::string(kMetricFallbackDecisions))
                             .Help(
                                 "Requests decided by the fallback policy because no model "
                                 "was active.")
                             .Register(*registry_)
                             .Add({});
  resumes_ = &prometheus::BuildCounter()
                  .Name(std::string(kMetricResumes))
                  .Help("Resume advisories sent: UAVs handed back to their route.")
                  .Register(*registry_)
                  .Add({});
  shield_overrides_ = &prometheus::BuildCounter()
                           .Name(std::string(kMetricShieldOverrides))
                           .Help(
                               "Advisories the verifying shield changed from the policy's "
                               "proposal.")
                           .Register(*registry_)
                           .Add({});
  unresolvable_components_ = &prometheus::BuildCounter()
                                  .Name(std::string(kMetricUnresolvableComponents))
                                  .Help(
                                      "Conflict components for which every plan the shield "
                                      "examined was predicted to lose separation.")
                                  .Register(*registry_)
                                  .Add({});
  shield_overlapped_ = &prometheus::BuildCounter()
                            .Name(std::string(kMetricShieldOverlapped))
                            .Help(
                                "Shielded decisions taken by the overlapped path: clusters "
                                "formed and checked beside the policy.")
                            .Register(*registry_)
                            .Add({});
  inflight_ = &prometheus::BuildGauge()
                   .Name(std::string(kMetricInflight))
                   .Help("Requests being processed now.")
                   .Register(*registry_)
                   .Add({});
  serving_ = &prometheus::BuildGauge()
                  .Name(std::string(kMetricServing))
                  .Help("1 while the health service reports SERVING, else 0.")
                  .Register(*registry_)
                  .Add({});
  model_root_usable_ = &prometheus::BuildGauge()
                            .Name(std::string(kMetricModelRootUsable))
                            .Help("0 while the last poll of the model root found no complete "
                                  "version (missing, unreadable or empty), else 1.")
                            .Register(*registry_)
                            .Add({});
  // Nothing is known to be wrong before the first poll.
  model_root_usable_->Set(1.0);
}

void Metrics::RecordRequest(Method method, grpc::StatusCode code, double seconds) {
  const int m = static_cast<int>(method);
  int c = static_cast<int>(code);
  if (c < 0 || c >= kNumStatusCodes) c = static_cast<int>(grpc::StatusCode::UNKNOWN);
  requests_[m][c]->Increment();
  request_duration_[m]->Observe(seconds);
}

void Metrics::RecordStage(Stage stage, double seconds) {
  stage_duration_[static_cast<int>(stage)]->Observe(seconds);
}

void Metrics::RecordSnapshot(int uavs, int conflicts) {
  snapshot_uavs_->Observe(uavs);
  snapshot_conflicts_->Observe(conflicts);
}

void Metrics::RecordShield(double seconds, int overrides, int unresolvable_components,
                           bool overlapped) {
  stage_duration_[static_cast<int>(Stage::kShield)]->Observe(seconds);
  if (overrides > 0) shield_overrides_->Increment(overrides);
  if (unresolvable_components > 0) unresolvable_components_->Increment(unresolvable_components);
  if (overlapped) shield_overlapped_->Increment();
}

void Metrics::SetActiveModel(std::string_view name, int64_t version) {
  MutexLock lock(&model_info_mu_);
  if (model_info_ != nullptr) model_info_family_->Remove(model_info_);
  model_info_ =
      &model_info_family_->Add({{"name", std::string(name)}, {"version", std::to_string(version)}});
  model_info_->Set(1.0);
}

void Metrics::ClearActiveModel() {
  MutexLock lock(&model_info_mu_);
  if (model_info_ != nullptr) model_info_family_->Remove(model_info_);
  model_info_ = nullptr;
}

void Metrics::IncModelSwaps() { model_swaps_->Increment(); }
void Metrics::IncRefusedLoads() { refused_loads_->Increment(); }
void Metrics::IncFallbackDecisions() { fallback_decisions_->Increment(); }

void Metrics::RecordResumes(int resumes) {
  if (resumes > 0) resumes_->Increment(resumes);
}
void Metrics::SetServing(bool serving) { serving_->Set(serving ? 1.0 : 0.0); }
void Metrics::SetModelRootUsable(bool usable) { model_root_usable_->Set(usable ? 1.0 : 0.0); }

std::string Metrics::TextExposition() const {
  return prometheus::TextSerializer().Serialize(registry_->Collect());
}

}  // namespace uavcr::server
