// The service's Prometheus metrics (prometheus-cpp), served as text on /metrics of the
// metrics port. Names are a contract with deploy/ (dashboards, alerts): keep them.
//
//   uavcr_requests_total{method,code}            counter   one per answered request; a stream
//                                                          counts each message it answers
//                                                          (an error answer ends the stream)
//   uavcr_request_duration_seconds{method}       histogram server time of one request
//   uavcr_stage_duration_seconds{stage}          histogram validate | detect | policy |
//                                                          shield (only requests the shield
//                                                          checked)
//   uavcr_snapshot_uavs                          histogram UAVs per snapshot
//   uavcr_snapshot_conflicts                     histogram pairwise conflicts per snapshot
//   uavcr_model_info{name,version}               gauge     1 for the active model; no series
//                                                          when no model is active
//   uavcr_model_swaps_total                      counter   changes of the active model
//                                                          (the first activation included)
//   uavcr_model_refused_loads_total              counter   versions refused at load/warm-up
//   uavcr_fallback_decisions_total               counter   requests the fallback policy
//                                                          decided for lack of a model
//   uavcr_shield_overrides_total                 counter   advisories the verifying shield
//                                                          changed from the policy's proposal
//   uavcr_unresolvable_components_total          counter   conflict components the shield
//                                                          found unresolvable at decision time
//   uavcr_shield_overlapped_total                counter   shielded decisions taken by the
//                                                          overlapped path: clusters formed
//                                                          and checked beside a policy that
//                                                          decides by component (snapshots of
//                                                          128+ advised UAVs, shield threads
//                                                          > 1)
//   uavcr_resumes_total                          counter   ADVISORY_ACTION_RESUME advisories
//                                                          sent (resumption, issue 12)
//   uavcr_inflight_requests                      gauge     requests being processed (a stream
//                                                          message until its answer is sent)
//   uavcr_serving                                gauge     1 when health says SERVING
//   uavcr_model_root_usable                      gauge     0 while the last poll of the model
//                                                          root found no complete version
//                                                          (missing, unreadable or empty);
//                                                          1 otherwise (no root configured
//                                                          included)
//
// method is GetAdvisories | StreamAdvisories | DetectConflicts; code is the canonical gRPC
// code name (OK, INVALID_ARGUMENT, ...). No per-UAV or per-request labels. Every series of
// requests_total and of the histograms exists from the start (at zero).
//
// Thread safety: every method may be called from any thread.
#ifndef UAVCR_SERVER_METRICS_H_
#define UAVCR_SERVER_METRICS_H_

#include <grpcpp/support/status.h>
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "absl/base/thread_annotations.h"
#include "core/mutex.h"
#include "server/status_util.h"

namespace uavcr::server {

inline constexpr std::string_view kMetricRequests = "uavcr_requests_total";
inline constexpr std::string_view kMetricRequestDuration = "uavcr_request_duration_seconds";
inline constexpr std::string_view kMetricStageDuration = "uavcr_stage_duration_seconds";
inline constexpr std::string_view kMetricSnapshotUavs = "uavcr_snapshot_uavs";
inline constexpr std::string_view kMetricSnapshotConflicts = "uavcr_snapshot_conflicts";
inline constexpr std::string_view kMetricModelInfo = "uavcr_model_info";
inline constexpr std::string_view kMetricModelSwaps = "uavcr_model_swaps_total";
inline constexpr std::string_view kMetricRefusedLoads = "uavcr_model_refused_loads_total";
inline constexpr std::string_view kMetricFallbackDecisions = "uavcr_fallback_decisions_total";
inline constexpr std::string_view kMetricShieldOverrides = "uavcr_shield_overrides_total";
inline constexpr std::string_view kMetricUnresolvableComponents =
    "uavcr_unresolvable_components_total";
inline constexpr std::string_view kMetricShieldOverlapped = "uavcr_shield_overlapped_total";
inline constexpr std::string_view kMetricResumes = "uavcr_resumes_total";
inline constexpr std::string_view kMetricInflight = "uavcr_inflight_requests";
inline constexpr std::string_view kMetricServing = "uavcr_serving";
inline constexpr std::string_view kMetricModelRootUsable = "uavcr_model_root_usable";

enum class Method : int { kGetAdvisories = 0, kStreamAdvisories = 1, kDetectConflicts = 2 };
inline constexpr int kNumMethods = 3;
std::string_view MethodName(Method method);

enum class Stage : int { kValidate = 0, kDetect = 1, kPolicy = 2, kShield = 3 };
inline constexpr int kNumStages = 4;
std::string_view StageName(Stage stage);

class Metrics {
 public:
  // Registers every family in `registry` (a fresh one when null).
  explicit Metrics(std::shared_ptr<prometheus::Registry> registry = nullptr);
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  const std::shared_ptr<prometheus::Registry>& registry() const { return registry_; }

  void RecordRequest(Method method, grpc::StatusCode code, double seconds);
  void RecordStage(Stage stage, double seconds);
  void RecordSnapshot(int uavs, int conflicts);
  // One shielded decision: the shield stage's time, the advisories it changed, the
  // components it found unresolvable and whether it checked clusters beside the policy.
  void RecordShield(double seconds, int overrides, int unresolvable_components, bool overlapped);

  // Replaces the info series: exactly one {name, version} = 1, or none after Clear.
  void SetActiveModel(std::string_view name, int64_t version);
  void ClearActiveModel();
  void IncModelSwaps();
  void IncRefusedLoads();
  void IncFallbackDecisions();
  // Resume advisories of one request.
  void RecordResumes(int resumes);
  void SetServing(bool serving);
  void SetModelRootUsable(bool usable);
  void IncInflight() { inflight_->Increment(); }
  void DecInflight() { inflight_->Decrement(); }

  // uavcr_inflight_requests + 1 for the guard's lifetime: InflightGuard g(metrics);
  // a null `m` counts nothing.
  class InflightGuard {
   public:
    explicit InflightGuard(Metrics* m) : g_(m != nullptr ? m->inflight_ : nullptr) {
      if (g_ != nullptr) g_->Increment();
    }
    ~InflightGuard() {
      if (g_ != nullptr) g_->Decrement();
    }
    InflightGuard(const InflightGuard&) = delete;
    InflightGuard& operator=(const InflightGuard&) = delete;

   private:
    prometheus::Gauge* g_;
  };

  // The Prometheus text exposition of the registry (what /metrics serves).
  std::string TextExposition() const;

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  std::array<std::array<prometheus::Counter*, kNumStatusCodes>, kNumMethods> requests_{};
  std::array<prometheus::Histogram*, kNumMethods> request_duration_{};
  std::array<prometheus::Histogram*, kNumStages> stage_duration_{};
  prometheus::Histogram* snapshot_uavs_ = nullptr;
  prometheus::Histogram* snapshot_conflicts_ = nullptr;
  prometheus::Family<prometheus::Gauge>* model_info_family_ = nullptr;
  Mutex model_info_mu_;
  prometheus::Gauge* model_info_ ABSL_GUARDED_BY(model_info_mu_) = nullptr;
  prometheus::Counter* model_swaps_ = nullptr;
  prometheus::Counter* refused_loads_ = nullptr;
  prometheus::Counter* fallback_decisions_ = nullptr;
  prometheus::Counter* resumes_ = nullptr;
  prometheus::Counter* shield_overrides_ = nullptr;
  prometheus::Counter* unresolvable_components_ = nullptr;
  prometheus::Counter* shield_overlapped_ = nullptr;
  prometheus::Gauge* inflight_ = nullptr;
  prometheus::Gauge* serving_ = nullptr;
  prometheus::Gauge* model_root_usable_ = nullptr;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_METRICS_H_
