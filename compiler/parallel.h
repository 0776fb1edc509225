// The one fork-join of sdfc and its one thread-count policy. Every place
// that shares work among threads (`sdfc eval`'s chunks, the mesher's slabs,
// the grid's member boxes, the CPU renderer's tiles) asks worker_count how
// many workers to run and runs them with run_parallel, so an exception in a
// worker (bad_alloc, say) reaches the caller instead of ending the process.
#pragma once
#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace sdf {

// The most workers one fork-join runs, whatever was requested or the
// machine has: each worker holds its own state (an evaluator, scratch
// buffers), so the bound keeps memory bounded on a many-core machine.
// `sdfc eval --threads` and `sdfc mesh --threads` refuse more.
inline constexpr unsigned kMaxWorkers = 256;

// How many workers share work_items independent pieces of work: requested
// when it is not 0 (a --threads flag), else every core the machine reports
// (std::thread::hardware_concurrency(), 1 when it reports none); then at
// most kMaxWorkers and at most one worker per piece, and at least 1 (for no
// pieces too).
inline size_t worker_count(size_t work_items, unsigned requested = 0) {
  size_t n = requested ? requested : std::max(1u, std::thread::hardware_concurrency());
  return std::max<size_t>(1, std::min({n, size_t{kMaxWorkers}, work_items}));
}

// work(i) for every i < n, on n - 1 new threads and the caller's (i = 0),
// then joins them all; nothing for n = 0. An exception thrown by a worker
// is caught in it and rethrown in the caller once every worker has ended
// (the one of the lowest i when several threw); the others run to their
// end. A thread that cannot be started is the same: the ones started are
// joined, and std::system_error reaches the caller.
inline void run_parallel(size_t n, const std::function<void(size_t)>& work) {
  if (n == 0) return;
  std::vector<std::exception_ptr> failed(n);
  auto guarded = [&](size_t i) {
    try {
      work(i);
    } catch (...) {
      failed[i] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> threads;
    for (size_t i = 1; i < n; ++i) threads.emplace_back(guarded, i);
    guarded(0);
  }
  for (std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace sdf
