#include "core/fork_join.h"

#include <stdexcept>
#include <string>

namespace uavcr {

ForkJoinPool::ForkJoinPool(int threads) {
  if (threads < 1) {
    throw std::invalid_argument("ForkJoinPool: threads=" + std::to_string(threads) +
                                " must be at least 1");
  }
  for (int t = 1; t < threads; ++t) helpers_.emplace_back([this] { Help(); });
}

ForkJoinPool::~ForkJoinPool() {
  {
    MutexLock lock(&mu_);
    stop_ = true;
  }
  for (std::thread& t : helpers_) t.join();
}

void ForkJoinPool::Work(const std::function<void(int)>& body, int count) {
  for (int k = next_.fetch_add(1); k < count; k = next_.fetch_add(1)) body(k);
}

void ForkJoinPool::Run(int count, const std::function<void(int)>& body) {
  if (count <= 0) return;
  std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
  if (helpers_.empty() || count == 1 || !busy.owns_lock()) {
    for (int k = 0; k < count; ++k) body(k);
    return;
  }
  {
    MutexLock lock(&mu_);
    next_.store(0);
    body_ = &body;
    count_ = count;
    ++call_;
  }
  Work(body, count);
  MutexLock lock(&mu_);
  // A helper that joins late finds no body left and leaves at once.
  mu_.Await([this]() UAVCR_NO_THREAD_SAFETY_ANALYSIS { return working_ == 0; });
  body_ = nullptr;
}

ParallelRunner ForkJoinPool::Runner() {
  return [this](int count, const std::function<void(int)>& body) { Run(count, body); };
}

void ForkJoinPool::Help() {
  uint64_t seen = 0;
  while (true) {
    const std::function<void(int)>* body = nullptr;
    int count = 0;
    {
      MutexLock lock(&mu_);
      mu_.Await([&]() UAVCR_NO_THREAD_SAFETY_ANALYSIS {
        return stop_ || (body_ != nullptr && call_ != seen);
      });
      if (stop_) return;
      seen = call_;
      body = body_;
      count = count_;
      ++working_;
    }
    Work(*body, count);
    MutexLock lock(&mu_);
    --working_;
  }
}

}  // namespace uavcr
