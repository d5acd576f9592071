// The fork-join pool: every body runs exactly once whatever the number of threads, callers
// that find the helpers taken run their bodies themselves, and bad sizes are refused.
#include "core/fork_join.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/mutex.h"

namespace uavcr {
namespace {

TEST(ForkJoinPoolTest, EveryBodyRunsOnceWhateverTheThreads) {
  for (int threads : {1, 2, 4}) {
    ForkJoinPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int count : {0, 1, 2, 7, 1000}) {
      std::vector<std::atomic<int>> runs(static_cast<size_t>(count));
      pool.Run(count, [&](int k) { runs[static_cast<size_t>(k)].fetch_add(1); });
      for (int k = 0; k < count; ++k) EXPECT_EQ(runs[k].load(), 1) << threads << " " << k;
    }
  }
}

TEST(ForkJoinPoolTest, HelpersTakePartInALongCall) {
  ForkJoinPool pool(3);
  Mutex mu;
  std::set<std::thread::id> seen;
  // Bodies that wait a little give the helpers time to wake and take some.
  pool.Run(60, [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    MutexLock lock(&mu);
    seen.insert(std::this_thread::get_id());
  });
  MutexLock lock(&mu);
  EXPECT_GT(seen.size(), 1u);
}

TEST(ForkJoinPoolTest, ConcurrentCallersAllFinishWithTheirOwnBodies) {
  ForkJoinPool pool(2);
  const ParallelRunner runner = pool.Runner();
  constexpr int kCallers = 6;
  std::vector<long> sums(kCallers, 0);
  std::vector<std::thread> callers;
  for (int c = 0; c < kCallers; ++c) {
    callers.emplace_back([&, c] {
      for (int rep = 0; rep < 50; ++rep) {
        std::vector<std::atomic<long>> part(8);
        runner(8, [&](int k) { part[static_cast<size_t>(k)] += (c + 1) * (k + 1); });
        long sum = 0;
        for (const auto& p : part) sum += p.load();
        sums[c] += sum;
      }
    });
  }
  for (std::thread& t : callers) t.join();
  for (int c = 0; c < kCallers; ++c) EXPECT_EQ(sums[c], 50L * (c + 1) * 36) << c;
}

TEST(ForkJoinPoolTest, RefusesAPoolWithoutThreads) {
  EXPECT_THROW(ForkJoinPool(0), std::invalid_argument);
}

}  // namespace
}  // namespace uavcr
