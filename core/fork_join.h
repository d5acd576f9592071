// A fixed set of helper threads for work that splits into independent bodies within one call
// (the shield's clusters of a large snapshot, core/shield.h): a ParallelRunner whose calls
// run their bodies on the calling thread and the helpers together.
//
// One call at a time has the helpers. A call that finds them taken runs its bodies on its own
// thread alone, at once: concurrent callers (a server's concurrent requests) already keep the
// cores busy, and waiting for the helpers would only add latency.
//
// Thread safety: Run and Runner from any thread. Bodies must not throw.
#ifndef UAVCR_CORE_FORK_JOIN_H_
#define UAVCR_CORE_FORK_JOIN_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "core/mutex.h"

namespace uavcr {

// Runs body(0), ..., body(count - 1), possibly at once on several threads, and returns when
// every call has returned. Bodies touch disjoint state; the runner may run them all on the
// calling thread. Bodies start in index order, so a body may wait for an earlier one to get
// somewhere (ShieldPolicy::DecideOverlapped's checks wait for its policy and its clusters,
// bodies 0 and 1).
using ParallelRunner = std::function<void(int count, const std::function<void(int)>& body)>;

class ForkJoinPool {
 public:
  // `threads` >= 1 threads per call, the caller's included: threads - 1 helpers.
  explicit ForkJoinPool(int threads);
  ~ForkJoinPool();
  ForkJoinPool(const ForkJoinPool&) = delete;
  ForkJoinPool& operator=(const ForkJoinPool&) = delete;

  // body(0), ..., body(count - 1), each once; returns when all have returned.
  void Run(int count, const std::function<void(int)>& body);
  // Run as a ParallelRunner; the pool must outlive it.
  ParallelRunner Runner();

  int threads() const { return static_cast<int>(helpers_.size()) + 1; }

 private:
  void Help();
  // Takes bodies of the current call until none is left.
  void Work(const std::function<void(int)>& body, int count);

  Mutex mu_;
  const std::function<void(int)>* body_ UAVCR_GUARDED_BY(mu_) = nullptr;
  int count_ UAVCR_GUARDED_BY(mu_) = 0;
  uint64_t call_ UAVCR_GUARDED_BY(mu_) = 0;  // the current call's number
  int working_ UAVCR_GUARDED_BY(mu_) = 0;    // helpers inside the current call
  bool stop_ UAVCR_GUARDED_BY(mu_) = false;
  std::atomic<int> next_{0};  // the current call's next body
  std::mutex busy_;           // held by the call that has the helpers
  std::vector<std::thread> helpers_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_FORK_JOIN_H_
