// A minimal deterministic parallel-for.
//
// parallel_for(n, threads, f) calls f(i) once for every i in [0, n), from up to `threads`
// threads (0 = hardware concurrency). Indices are handed out in chunks of consecutive ones to
// the calling thread and to persistent worker threads (created on first use and kept: the pose
// estimator makes ~70 parallel calls per estimate, and starting threads for each one cost
// measurable time). Results are deterministic as long as f(i) writes only to slot i and draws
// random numbers from a stream keyed by i (Rng::stream), never from a shared generator: which
// thread runs i does not matter.
//
// Exceptions: every chunk stops at its first throw and the one of the smallest index is
// rethrown on the calling thread (the same one for any thread count).
//
// Thread-safety: parallel_for may be called from several threads at once (calls share the
// workers one at a time); a call made from inside f runs serially on the calling thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

namespace ugrasp {

inline unsigned resolve_threads(unsigned requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1u : hw;
}

namespace detail {

/// Runs `job(worker)` on `helpers` pool threads (worker = 1..helpers) while the caller runs
/// job(0), and returns when all have finished. Workers sleep between jobs.
class WorkerPool {
 public:
  static WorkerPool& instance() {
    static WorkerPool pool;
    return pool;
  }
  static bool inside_worker() { return in_worker_; }

  void run(unsigned helpers, const std::function<void(unsigned)>& job) {
    std::lock_guard<std::mutex> one_call(call_mutex_);  // calls take the pool in turn
    {
      std::unique_lock<std::mutex> lock(mutex_);
      while (threads_.size() < helpers) {
        const unsigned id = static_cast<unsigned>(threads_.size()) + 1;
        threads_.emplace_back([this, id] { loop(id); });
      }
      job_ = &job;
      active_ = helpers;
      pending_ = helpers;
      ++generation_;
    }
    wake_.notify_all();
    in_worker_ = true;  // a nested call from job(0) runs serially
    job(0);
    in_worker_ = false;
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
  }

  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) t.join();
  }

 private:
  void loop(unsigned id) {
    in_worker_ = true;
    std::uint64_t seen = 0;
    for (;;) {
      const std::function<void(unsigned)>* job = nullptr;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        if (id > active_) continue;  // not needed for this call
        job = job_;
      }
      (*job)(id);
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::mutex call_mutex_, mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  const std::function<void(unsigned)>* job_ = nullptr;
  unsigned active_ = 0, pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  static inline thread_local bool in_worker_ = false;
};

}  // namespace detail

/// Chunk length for n items on t threads: ~8 chunks per thread (evens out the load: the cost of
/// f(i) varies, e.g. a pose far from the cloud costs tree queries, a close one grid lookups),
/// at least 1, at most 64 items.
inline std::size_t parallel_chunk(std::size_t n, unsigned t) {
  return std::clamp<std::size_t>(n / (8 * static_cast<std::size_t>(t)), 1, 64);
}

template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& f) {
  const unsigned t = std::min<std::size_t>(resolve_threads(threads), std::max<std::size_t>(n, 1));
  if (t <= 1 || n < 2 || detail::WorkerPool::inside_worker()) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  const std::size_t chunk = parallel_chunk(n, t);
  std::atomic<std::size_t> next{0};
  struct Failure {
    std::size_t index = std::numeric_limits<std::size_t>::max();
    std::exception_ptr error;
  };
  std::vector<Failure> failures(t);  // per thread: its smallest failing index
  const std::function<void(unsigned)> job = [&](unsigned w) {
    for (;;) {
      const std::size_t lo = next.fetch_add(chunk, std::memory_order_relaxed);
      if (lo >= n) return;
      const std::size_t hi = std::min(n, lo + chunk);
      for (std::size_t i = lo; i < hi; ++i) {
        try {
          f(i);
        } catch (...) {
          if (i < failures[w].index) failures[w] = {i, std::current_exception()};
          break;
        }
      }
    }
  };
  detail::WorkerPool::instance().run(t - 1, job);
  const auto first =
      std::min_element(failures.begin(), failures.end(),
                       [](const Failure& a, const Failure& b) { return a.index < b.index; });
  if (first->error) std::rethrow_exception(first->error);
}

}  // namespace ugrasp
