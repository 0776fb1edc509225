// The one fork-join (compiler/parallel.h): a worker's exception reaches the
// caller after every worker has ended, and the thread-count policy clamps as
// its header says.
#include "parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sdf {
namespace {

// Worker k throws at once; every other worker sleeps first, so a fork-join
// that rethrew before joining would see some of them unfinished.
void throw_in_worker(size_t n, size_t k) {
  std::atomic<size_t> finished{0};
  std::vector<int> ran(n, 0);
  try {
    run_parallel(n, [&](size_t i) {
      ran[i] = 1;
      if (i == k) throw std::bad_alloc();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      finished.fetch_add(1);
    });
    ADD_FAILURE() << "worker " << k << "'s exception did not reach the caller";
  } catch (const std::bad_alloc&) {
  }
  EXPECT_EQ(finished.load(), n - 1) << "worker " << k << " of " << n;
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(ran[i], 1) << "worker " << i << " never ran";
}

TEST(Parallel, WorkerExceptionReachesCallerAfterAllJoined) {
  throw_in_worker(6, 3);  // a started thread
  throw_in_worker(6, 5);  // the last
  throw_in_worker(6, 0);  // the caller's own
  throw_in_worker(1, 0);  // no thread started
}

TEST(Parallel, LowestFailedWorkerWins) {
  try {
    run_parallel(5, [](size_t i) {
      if (i == 4) throw std::runtime_error("four");
      if (i == 2) throw std::runtime_error("two");
    });
    ADD_FAILURE() << "no exception reached the caller";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "two");
  }
}

TEST(Parallel, EveryIndexOnceAndNoneForZero) {
  std::vector<std::atomic<int>> seen(37);
  run_parallel(seen.size(), [&](size_t i) { seen[i].fetch_add(1); });
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].load(), 1) << i;
  bool called = false;
  run_parallel(0, [&](size_t) { called = true; });
  EXPECT_FALSE(called);
}

TEST(Parallel, WorkerCountPolicy) {
  size_t cores = std::max(1u, std::thread::hardware_concurrency());
  EXPECT_EQ(worker_count(1000, 0), std::min<size_t>(cores, kMaxWorkers));  // every core
  EXPECT_EQ(worker_count(1000, 3), 3u);                                    // the request
  EXPECT_EQ(worker_count(2, 8), 2u);                                       // a worker a piece at most
  EXPECT_EQ(worker_count(1, 0), 1u);
  EXPECT_EQ(worker_count(0, 5), 1u);  // at least one
  EXPECT_EQ(worker_count(0, 0), 1u);
  EXPECT_EQ(worker_count(100000, 100000), size_t{kMaxWorkers});  // the bound on a request
  EXPECT_EQ(worker_count(100000, kMaxWorkers), size_t{kMaxWorkers});
  EXPECT_EQ(worker_count(100000, kMaxWorkers + 1), size_t{kMaxWorkers});
}

}  // namespace
}  // namespace sdf
