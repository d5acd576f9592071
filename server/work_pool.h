// A fixed pool of worker threads for the work that should not run on gRPC's own threads:
// large snapshots (server/advisory_service.h). Tasks run in submission order, each on one
// of the pool's threads.
//
// Thread safety: Submit from any thread; Stop (or the destructor) from one thread, after
// which Submit runs the task on the caller's thread.
#ifndef UAVCR_SERVER_WORK_POOL_H_
#define UAVCR_SERVER_WORK_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace uavcr::server {

class WorkPool {
 public:
  // `threads` >= 1.
  explicit WorkPool(int threads);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  void Submit(std::function<void()> task);
  // Runs what is queued, then joins the threads. Idempotent.
  void Stop();

  int threads() const { return static_cast<int>(threads_.size()); }

 private:
  void Run();

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_WORK_POOL_H_
