// A fixed pool of worker threads for the work that should not run on gRPC's own threads:
// large snapshots (server/advisory_service.h). Tasks are taken in submission order, each by
// one of the pool's threads (a task handed to a waking worker may start after a later one).
//
// A task goes to the worker that became idle last, not to whichever wakes first: at low load
// (one request at a time) the same thread takes every request, and its thread-local scratch
// (the shield's plans and outcome tables, a few MB for a city snapshot) stays warm in its
// core's caches. Measured with a 1,000-UAV city snapshot at concurrency 1: the shield stage
// takes 2.04-2.12 ms so, 2.17 ms when each task went to whichever worker woke first.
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

  // An empty `task` is refused (std::invalid_argument): a worker handed one would wait for good.
  void Submit(std::function<void()> task) ABSL_LOCKS_EXCLUDED(mu_);
  // Runs what is queued, then joins the threads. Idempotent.
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);

  int threads() const { return static_cast<int>(threads_.size()); }
  // Workers waiting for a task.
  int idle() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void Run(int worker) ABSL_LOCKS_EXCLUDED(mu_);

  mutable Mutex mu_;
  // Tasks no idle worker was there for; empty while a worker is idle.
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mu_);
  std::vector<int> idle_ ABSL_GUARDED_BY(mu_);  // idle workers, the last to become idle last
  std::vector<std::function<void()>> handed_ ABSL_GUARDED_BY(mu_);  // per worker: its next task
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> threads_;  // set by the constructor, joined by Stop
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_WORK_POOL_H_
