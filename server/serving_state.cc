#include "server/serving_state.h"

#include "server/log.h"

namespace uavcr::server {

ServingState::ServingState(FallbackPolicy fallback, Metrics* metrics)
    : fallback_(fallback), metrics_(metrics) {
  if (metrics_ != nullptr) metrics_->SetServing(false);
}

void ServingState::Attach(grpc::HealthCheckServiceInterface* health) {
  MutexLock lock(&mu_);
  health_ = health;
  PublishLocked();
}

void ServingState::SetInitialPollDone() {
  MutexLock lock(&mu_);
  const bool before = ServingLocked();
  initial_poll_done_ = true;
  PublishLocked();
  if (!before && ServingLocked()) {
    LogInfo("serving")
        .Kv("model_active", model_active_)
        .Kv("fallback", FallbackPolicyName(fallback_));
  } else if (!ServingLocked()) {
    LogWarn("not_serving").Kv("reason", "no model is active and --fallback-policy=unavailable");
  }
}

void ServingState::SetModelActive() {
  MutexLock lock(&mu_);
  const bool before = ServingLocked();
  model_active_ = true;
  PublishLocked();
  if (!before && ServingLocked()) LogInfo("serving").Kv("model_active", true);
}

void ServingState::SetDraining() {
  MutexLock lock(&mu_);
  draining_ = true;
  PublishLocked();
}

bool ServingState::serving() const {
  MutexLock lock(&mu_);
  return ServingLocked();
}

bool ServingState::draining() const {
  MutexLock lock(&mu_);
  return draining_;
}

bool ServingState::ServingLocked() const {
  return initial_poll_done_ && (model_active_ || fallback_ != FallbackPolicy::kUnavailable) &&
         !draining_;
}

void ServingState::PublishLocked() {
  const bool serving = ServingLocked();
  if (health_ != nullptr) {
    health_->SetServingStatus("", serving);
    health_->SetServingStatus(kAdvisoryServiceName, serving);
  }
  if (metrics_ != nullptr) metrics_->SetServing(serving);
}

}  // namespace uavcr::server
