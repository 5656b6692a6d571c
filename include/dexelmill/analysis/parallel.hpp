// A minimal parallel loop for offline sweeps: runs fn(i) for i in [0, n) on `jobs` threads.
#pragma once

#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace dexelmill::analysis {

template <class Fn>
void parallel_for(std::size_t n, unsigned jobs, Fn&& fn) {
  if (jobs <= 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

// The same, reporting the fraction of items done to `progress` (serialised; may be empty).
template <class Fn>
void parallel_for(std::size_t n, unsigned jobs, Fn&& fn, const std::function<void(double)>& progress) {
  std::atomic<std::size_t> done{0};
  std::mutex m;
  parallel_for(n, jobs, [&](std::size_t i) {
    fn(i);
    const std::size_t d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(m);
      progress(static_cast<double>(d) / static_cast<double>(n));
    }
  });
}

inline unsigned default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : n;
}

}  // namespace dexelmill::analysis
