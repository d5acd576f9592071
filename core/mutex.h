// A mutex that clang's thread-safety analysis can check and ThreadSanitizer can see.
//
// Members guarded by a lock carry ABSL_GUARDED_BY(mu_) (or UAVCR_GUARDED_BY in core), and
// clang's -Wthread-safety checks them on every build with clang (the sanitizer builds of
// deploy/hardening.sh among them). That needs a lock type annotated as a capability, which
// libstdc++'s std::mutex is not. absl::Mutex is, but Debian's abseil is not built with
// ThreadSanitizer, which then cannot see it synchronise and reports races inside locked code.
// So: std::mutex underneath (TSan intercepts pthreads), the annotations on top.
//
// Await* wait, with the lock held, until a condition over guarded state holds, as absl::Mutex
// does: every Unlock wakes the waiters, which re-check. The mutexes of this project guard
// little state and see few waiters, so the broadcast costs next to nothing.
#ifndef UAVCR_CORE_MUTEX_H_
#define UAVCR_CORE_MUTEX_H_

#include <chrono>
#include <condition_variable>
#include <mutex>

#if defined(__clang__)
#define UAVCR_THREAD_ANNOTATION(x) __attribute__((x))
#else
#define UAVCR_THREAD_ANNOTATION(x)
#endif

#define UAVCR_CAPABILITY(x) UAVCR_THREAD_ANNOTATION(capability(x))
#define UAVCR_SCOPED_CAPABILITY UAVCR_THREAD_ANNOTATION(scoped_lockable)
#define UAVCR_GUARDED_BY(x) UAVCR_THREAD_ANNOTATION(guarded_by(x))
#define UAVCR_ACQUIRE(...) UAVCR_THREAD_ANNOTATION(acquire_capability(__VA_ARGS__))
#define UAVCR_RELEASE(...) UAVCR_THREAD_ANNOTATION(release_capability(__VA_ARGS__))
#define UAVCR_REQUIRES(...) UAVCR_THREAD_ANNOTATION(requires_capability(__VA_ARGS__))
// For the condition lambdas of Await*: they run with the lock held, which the analysis
// cannot follow into a lambda.
#define UAVCR_NO_THREAD_SAFETY_ANALYSIS UAVCR_THREAD_ANNOTATION(no_thread_safety_analysis)

namespace uavcr {

class UAVCR_CAPABILITY("mutex") Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  void Lock() UAVCR_ACQUIRE() { mu_.lock(); }
  void Unlock() UAVCR_RELEASE() {
    mu_.unlock();
    changed_.notify_all();
  }

  // Returns once `condition()` holds; the lock is held throughout except while waiting.
  template <typename Condition>
  void Await(Condition condition) UAVCR_REQUIRES(this) {
    std::unique_lock<std::mutex> lock(mu_, std::adopt_lock);
    changed_.wait(lock, condition);
    lock.release();
  }

  // As Await, but gives up after `timeout`; returns whether the condition holds.
  template <typename Condition, typename Rep, typename Period>
  bool AwaitWithTimeout(Condition condition, std::chrono::duration<Rep, Period> timeout)
      UAVCR_REQUIRES(this) {
    std::unique_lock<std::mutex> lock(mu_, std::adopt_lock);
    const bool holds = changed_.wait_for(lock, timeout, condition);
    lock.release();
    return holds;
  }

 private:
  std::mutex mu_;
  std::condition_variable changed_;
};

// Holds a Mutex for its scope.
class UAVCR_SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex* mu) UAVCR_ACQUIRE(mu) : mu_(mu) { mu_->Lock(); }
  ~MutexLock() UAVCR_RELEASE() { mu_->Unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex* const mu_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_MUTEX_H_
