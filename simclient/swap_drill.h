// The hot-swap drill of `uavcr-sim load --swap-every S --admin HOST:PORT`: while the load
// runs, every S seconds it asks the ModelAdmin service for the versions (ListModels) and
// activates the one after the active version, in (name, version) order, cycling; with one
// version it reloads it (LoadModel, then ActivateModel). Refused versions are skipped.
// The load test's replies say which version decided (DecisionSource.model_version); the
// goal is zero failed requests across the swaps. Activations pin the server to a version;
// ResumeFollowingLatest undoes that at the end.
//
// Thread safety: Start/Stop from one thread; report() any time.
#ifndef UAVCR_SIMCLIENT_SWAP_DRILL_H_
#define UAVCR_SIMCLIENT_SWAP_DRILL_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/mutex.h"
#include "report/json_writer.h"
#include "uavcr/v1/admin_service.grpc.pb.h"

namespace uavcr::sim {

struct SwapDrillOptions {
  double every_s = 5.0;
  std::string token;            // bearer token of the admin port ("" = none)
  std::string model_name;       // only versions of this model ("" = all)
  double rpc_timeout_s = 60.0;  // loading a version may take a while
  std::ostream* log = nullptr;  // a line per swap
};

struct SwapRecord {
  double t_s = 0.0;  // since Start
  std::string name;
  int64_t version = 0;
  bool reload = false;  // the only version, reloaded
  bool ok = false;
  std::string error;
};

struct SwapDrillReport {
  int swaps = 0;  // successful activations
  int failures = 0;
  std::vector<SwapRecord> records;
  std::vector<int64_t> versions_available;  // at the last ListModels
};

class SwapDrill {
 public:
  SwapDrill(std::shared_ptr<grpc::Channel> admin, SwapDrillOptions options);
  ~SwapDrill();

  // Checks the admin service answers (ListModels) and starts the drill's thread.
  absl::Status Start() ABSL_LOCKS_EXCLUDED(mu_);
  // Stops after the swap in progress, if any.
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);
  // One step of the drill (also what the thread does every `every_s`).
  SwapRecord SwapOnce() ABSL_LOCKS_EXCLUDED(mu_);
  // After the drill: ActivateModel{version 0}, so the server, pinned by the drill's
  // activations, follows the highest version again (admin_service.proto).
  absl::Status ResumeFollowingLatest();

  SwapDrillReport report() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void Loop() ABSL_LOCKS_EXCLUDED(mu_);
  void Authorize(grpc::ClientContext* context) const;

  std::unique_ptr<v1::ModelAdmin::Stub> stub_;
  SwapDrillOptions options_;
  // Set by Start before the thread starts; the same instant on both clocks.
  std::chrono::steady_clock::time_point t0_;
  absl::Time t0_wall_;
  std::thread thread_;  // Start and Stop only (one thread)
  mutable Mutex mu_;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;  // the drill's thread waits on it
  SwapDrillReport report_ ABSL_GUARDED_BY(mu_);
};

void WriteSwapReportJson(const SwapDrillReport& r, report::JsonWriter* json);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_SWAP_DRILL_H_
