// run_parallel: work(i) for i < n on n - 1 new threads and the caller's; an
// exception in any (bad_alloc) is rethrown in the caller once all have
// ended. The one fork-join of `sdfc eval`'s chunks and the mesher's slabs.
#pragma once
#include <cstddef>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace sdf {

inline void run_parallel(size_t n, const std::function<void(size_t)>& work) {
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
