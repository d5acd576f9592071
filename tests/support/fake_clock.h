// A clock for the `clock` seams of the server and its parts (Server::Options,
// ModelRegistry::Options, ModelSource::Options, AdminService::Options): time stands still
// until the test moves it, so timestamps and "at most once a minute" are exact.
//
// Thread safety: every method may be called from any thread (the server reads the clock
// from its own threads).
#ifndef UAVCR_TESTS_SUPPORT_FAKE_CLOCK_H_
#define UAVCR_TESTS_SUPPORT_FAKE_CLOCK_H_

#include <functional>

#include "absl/base/thread_annotations.h"
#include "core/mutex.h"
#include "absl/time/time.h"

namespace uavcr::test_support {

class FakeClock {
 public:
  explicit FakeClock(absl::Time start = absl::FromUnixSeconds(1700000000)) : now_(start) {}

  absl::Time Now() const {
    uavcr::MutexLock lock(&mu_);
    return now_;
  }
  void Advance(absl::Duration d) {
    uavcr::MutexLock lock(&mu_);
    now_ += d;
  }
  // A clock function that reads this clock; the FakeClock must outlive its users.
  std::function<absl::Time()> AsFunction() const {
    return [this] { return Now(); };
  }

 private:
  mutable uavcr::Mutex mu_;
  absl::Time now_ ABSL_GUARDED_BY(mu_);
};

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_FAKE_CLOCK_H_
