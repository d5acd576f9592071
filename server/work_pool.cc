#include "server/work_pool.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace uavcr::server {

WorkPool::WorkPool(int threads) {
  const int n = std::max(1, threads);
  {
    MutexLock lock(&mu_);
    handed_.resize(n);
  }
  for (int i = 0; i < n; ++i) threads_.emplace_back([this, i] { Run(i); });
}

WorkPool::~WorkPool() { Stop(); }

void WorkPool::Submit(std::function<void()> task) {
  if (!task) throw std::invalid_argument("WorkPool::Submit: empty task");
  {
    MutexLock lock(&mu_);
    if (!stop_) {
      if (idle_.empty()) {
        queue_.push_back(std::move(task));
      } else {
        handed_[idle_.back()] = std::move(task);
        idle_.pop_back();
      }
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

int WorkPool::idle() const {
  MutexLock lock(&mu_);
  return static_cast<int>(idle_.size());
}

void WorkPool::Run(int worker) {
  while (true) {
    std::function<void()> task;
    {
      MutexLock lock(&mu_);
      if (!queue_.empty()) {
        task = std::move(queue_.front());
        queue_.pop_front();
      } else {
        idle_.push_back(worker);
        mu_.Await([this, worker]() UAVCR_NO_THREAD_SAFETY_ANALYSIS {
          return stop_ || handed_[worker] != nullptr;
        });
        if (handed_[worker] == nullptr) {
          // Stopping with nothing handed over. Nothing is queued either: nothing is while a
          // worker is idle, and after Stop, Submit runs its task itself.
          idle_.erase(std::find(idle_.begin(), idle_.end(), worker));
          return;
        }
        task = std::move(handed_[worker]);
        handed_[worker] = nullptr;
      }
    }
    task();
  }
}

}  // namespace uavcr::server
