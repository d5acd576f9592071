#include "server/work_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace uavcr::server {
namespace {

// Waits (bounded) until every worker of `pool` waits for a task.
void AwaitAllIdle(const WorkPool& pool) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (pool.idle() < pool.threads() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  ASSERT_EQ(pool.idle(), pool.threads());
}

// One task at a time goes to the worker that became idle last: every task on one thread.
TEST(WorkPoolTest, OneTaskAtATimeRunsOnTheWorkerIdleLast) {
  WorkPool pool(4);
  std::vector<std::thread::id> ran;
  for (int k = 0; k < 40; ++k) {
    ASSERT_NO_FATAL_FAILURE(AwaitAllIdle(pool));
    std::promise<std::thread::id> done;
    pool.Submit([&done] { done.set_value(std::this_thread::get_id()); });
    ran.push_back(done.get_future().get());
  }
  EXPECT_EQ(std::set<std::thread::id>(ran.begin(), ran.end()).size(), 1u);
  EXPECT_NE(ran.front(), std::this_thread::get_id());
}

// Concurrent tasks still spread over the workers, and every task runs, also those queued
// when Stop is called.
TEST(WorkPoolTest, BusyWorkersShareTasksAndStopRunsTheQueue) {
  std::atomic<int> count{0};
  std::mutex mu;
  std::set<std::thread::id> threads;
  {
    WorkPool pool(3);
    std::promise<void> release;
    std::shared_future<void> gate = release.get_future().share();
    for (int k = 0; k < 3; ++k) {
      pool.Submit([&, gate] {
        {
          std::lock_guard<std::mutex> lock(mu);
          threads.insert(std::this_thread::get_id());
        }
        gate.wait();
        ++count;
      });
    }
    for (int k = 0; k < 50; ++k) pool.Submit([&count] { ++count; });
    // The three blocked tasks hold all three workers at once.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      std::lock_guard<std::mutex> lock(mu);
      if (threads.size() == 3) break;
    }
    release.set_value();
    pool.Stop();
    EXPECT_EQ(count.load(), 53);
    // After Stop a task runs on the caller's thread.
    std::thread::id where;
    pool.Submit([&where] { where = std::this_thread::get_id(); });
    EXPECT_EQ(where, std::this_thread::get_id());
  }
  EXPECT_EQ(threads.size(), 3u);
}

// A task handed to an idle worker just before Stop still runs before Stop returns; an empty
// task is refused.
TEST(WorkPoolTest, StopRunsATaskHandedButNotStarted) {
  for (int k = 0; k < 20; ++k) {
    std::atomic<bool> ran{false};
    WorkPool pool(2);
    ASSERT_NO_FATAL_FAILURE(AwaitAllIdle(pool));
    pool.Submit([&ran] { ran = true; });
    pool.Stop();
    EXPECT_TRUE(ran.load()) << k;
  }
  WorkPool pool(1);
  EXPECT_THROW(pool.Submit(std::function<void()>()), std::invalid_argument);
}

}  // namespace
}  // namespace uavcr::server
