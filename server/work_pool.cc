#include "server/work_pool.h"

#include <algorithm>
#include <utility>

namespace uavcr::server {

WorkPool::WorkPool(int threads) {
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { Run(); });
}

WorkPool::~WorkPool() { Stop(); }

void WorkPool::Submit(std::function<void()> task) {
  {
    MutexLock lock(&mu_);
    if (!stop_) {
      queue_.push_back(std::move(task));
      return;
    }
  }
  task();
}

void WorkPool::Stop() {
  {
    MutexLock lock(&mu_);
    stop_ = true;
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void WorkPool::Run() {
  while (true) {
    std::function<void()> task;
    {
      MutexLock lock(&mu_);
      mu_.Await([this]() UAVCR_NO_THREAD_SAFETY_ANALYSIS { return TaskOrStopLocked(); });
      if (queue_.empty()) return;  // stopping, nothing left
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    task();
  }
}

}  // namespace uavcr::server
