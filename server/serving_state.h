// Whether the public port is SERVING, published to grpc.health.v1.Health (for "" and
// "uavcr.v1.ResolutionAdvisory") and to the uavcr_serving gauge:
//
//   serving = initial model poll done
//             and (a model is active or the fallback policy can answer)
//             and not draining
//
// The first poll of the model root gates SERVING so that a server with a model never
// answers its first requests with the fallback only because the model was still loading.
//
// Thread safety: all methods may be called from any thread.
#ifndef UAVCR_SERVER_SERVING_STATE_H_
#define UAVCR_SERVER_SERVING_STATE_H_

#include <grpcpp/health_check_service_interface.h>

#include "absl/base/thread_annotations.h"
#include "core/mutex.h"
#include "server/fallback_policy.h"
#include "server/metrics.h"

namespace uavcr::server {

inline constexpr char kAdvisoryServiceName[] = "uavcr.v1.ResolutionAdvisory";

class ServingState {
 public:
  ServingState(FallbackPolicy fallback, Metrics* metrics);

  // Publishes to `health` from now on (null detaches).
  void Attach(grpc::HealthCheckServiceInterface* health);
  void SetInitialPollDone();
  void SetModelActive();
  void SetDraining();

  bool serving() const;
  bool draining() const;

 private:
  bool ServingLocked() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  void PublishLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const FallbackPolicy fallback_;
  Metrics* const metrics_;
  mutable Mutex mu_;
  grpc::HealthCheckServiceInterface* health_ ABSL_GUARDED_BY(mu_) = nullptr;
  bool initial_poll_done_ ABSL_GUARDED_BY(mu_) = false;
  bool model_active_ ABSL_GUARDED_BY(mu_) = false;
  bool draining_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_SERVING_STATE_H_
