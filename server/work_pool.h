// A fixed pool of worker threads for the work that should not run on gRPC's own threads:
// large snapshots (server/advisory_service.h). Tasks run in submission order, each on one
// of the pool's threads.
//
// Thread safety: Submit from any thread; Stop (or the destructor) from one thread, after
// which Submit runs the task on the caller's thread.
#ifndef UAVCR_SERVER_WORK_POOL_H_
#define UAVCR_SERVER_WORK_POOL_H_

#include <deque>
#include <functional>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "core/mutex.h"

namespace uavcr::server {

class WorkPool {
 public:
  // `threads` >= 1.
  explicit WorkPool(int threads);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  void Submit(std::function<void()> task) ABSL_LOCKS_EXCLUDED(mu_);
  // Runs what is queued, then joins the threads. Idempotent.
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);

  int threads() const { return static_cast<int>(threads_.size()); }

 private:
  void Run() ABSL_LOCKS_EXCLUDED(mu_);
  bool TaskOrStopLocked() const ABSL_SHARED_LOCKS_REQUIRED(mu_) { return stop_ || !queue_.empty(); }

  Mutex mu_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mu_);
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> threads_;  // set by the constructor, joined by Stop
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_WORK_POOL_H_
