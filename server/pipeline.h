// The per-request pipeline behind the three RPCs, free of gRPC types:
//
//   validate (options, snapshot, extent) -> local frame + projection -> pair budget
//     -> BuildConflictGraph -> FindCompoundConflicts -> Policy::Decide
//     -> the verifying shield (unless the request or the server turns it off) -> response
//
// The model is read once at the start of a request (one atomic load) and held to its end.
// No policy is built per request: the DGN comes with the servable, the baselines are the
// server's, each also wrapped by the verifying shield, and a request that overrides the
// separation standard gets it through the conflict graph, which carries the standard it was
// detected with.
//
// Thread safety: const methods; any number of requests run concurrently.
#ifndef UAVCR_SERVER_PIPELINE_H_
#define UAVCR_SERVER_PIPELINE_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/cpa.h"
#include "core/fork_join.h"
#include "core/policy.h"
#include "server/fallback_policy.h"
#include "server/metrics.h"
#include "server/model_registry.h"
#include "server/servable.h"
#include "server/validate.h"
#include "uavcr/v1/advisory_service.pb.h"

namespace uavcr::server {

// The policy that decides one request.
struct PolicyChoice {
  const Policy* policy = nullptr;
  std::string name;  // DecisionSource.policy
  bool fallback = false;
  SeparationParams defaults;                   // the request's standard unless it overrides it
  std::shared_ptr<const ServableModel> model;  // holds the model for the request
  // `policy` wrapped by the verifying shield (applied when the request is shielded).
  std::shared_ptr<const ShieldPolicy> shielded;
};

// requested: "" (the model, or the fallback), "dgn" (the model only) or a baseline name.
// UNAVAILABLE when the model is required and none is active.
absl::StatusOr<PolicyChoice> ChoosePolicy(std::string_view requested,
                                          std::shared_ptr<const ServableModel> model,
                                          FallbackPolicy fallback,
                                          const BaselinePolicies& server_baselines);

class AdvisoryPipeline {
 public:
  struct Options {
    ValidationLimits limits;
    FallbackPolicy fallback = FallbackPolicy::kMvp;
    // Whether requests that do not say (RequestOptions.shield unset) are shielded.
    bool shield = true;
    // Whether requests that do not say (RequestOptions.resume unset) are resumed.
    bool resume = true;
    // Threads a large shielded snapshot spreads the shield's clusters over (ServerConfig).
    int shield_threads = 1;
    // Server clock (injected for tests); null = absl::Now.
    std::function<absl::Time()> clock;
  };

  // `registry` and `metrics` must outlive the pipeline; metrics may be null.
  AdvisoryPipeline(Options options, const ModelRegistry* registry, Metrics* metrics);

  // `cancelled` is polled between stages; true ends the request with CANCELLED.
  absl::Status Advise(const uavcr::v1::GetAdvisoriesRequest& request,
                      absl::FunctionRef<bool()> cancelled,
                      uavcr::v1::GetAdvisoriesResponse* response) const;
  absl::Status Detect(const uavcr::v1::DetectConflictsRequest& request,
                      absl::FunctionRef<bool()> cancelled,
                      uavcr::v1::DetectConflictsResponse* response) const;

  const Options& options() const { return options_; }

 private:
  absl::Status AdviseImpl(const uavcr::v1::GetAdvisoriesRequest& request,
                          absl::FunctionRef<bool()> cancelled,
                          uavcr::v1::GetAdvisoriesResponse* response) const;
  absl::Status DetectImpl(const uavcr::v1::DetectConflictsRequest& request,
                          absl::FunctionRef<bool()> cancelled,
                          uavcr::v1::DetectConflictsResponse* response) const;
  absl::Time Now() const;

  const Options options_;
  const ModelRegistry* const registry_;
  Metrics* const metrics_;
  const BaselinePolicies server_baselines_;  // also the fallback
  std::unique_ptr<ForkJoinPool> shield_pool_;  // null with one shield thread
  ParallelRunner shield_runner_;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_PIPELINE_H_
