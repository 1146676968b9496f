// A minimal deterministic parallel-for.
//
// parallel_for(n, threads, f) calls f(i) once for every i in [0, n), from up to `threads`
// threads (0 = hardware concurrency). Work is cut into contiguous blocks. Results are
// deterministic as long as f(i) writes only to slot i and draws random numbers from a stream
// keyed by i (Rng::stream), never from a shared generator.
//
// Exceptions thrown by f are rethrown on the calling thread (the first one, by index).
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace ugrasp {

inline unsigned resolve_threads(unsigned requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1u : hw;
}

template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& f) {
  const unsigned t = std::min<std::size_t>(resolve_threads(threads), std::max<std::size_t>(n, 1));
  if (t <= 1 || n < 2) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::vector<std::exception_ptr> errors(t);
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  auto run_block = [&](unsigned b) {
    const std::size_t lo = n * b / t, hi = n * (b + 1) / t;
    try {
      for (std::size_t i = lo; i < hi; ++i) f(i);
    } catch (...) {
      errors[b] = std::current_exception();
    }
  };
  for (unsigned b = 1; b < t; ++b) pool.emplace_back(run_block, b);
  run_block(0);
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace ugrasp
