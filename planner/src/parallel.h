// The planner's threads: workers whose exceptions reach the caller (the first exception any of
// them throws is rethrown once every thread has finished; an exception leaving a std::thread
// would terminate the process instead), and ParallelFor over an index range on top of them.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace tvmmp::planner {

class Workers {
 public:
  /// Starts `n` threads running `body`.
  template <class F>
  Workers(int n, F body) {
    for (int t = 0; t < n; ++t) {
      threads_.emplace_back([this, body]() {
        try {
          body();
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!error_) error_ = std::current_exception();
          failed_ = true;
        }
      });
    }
  }
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;
  ~Workers() {
    for (std::thread& t : threads_) {
      if (t.joinable()) t.join();
    }
  }
  /// Whether a thread has thrown (the others run on to the end of their work).
  bool failed() const { return failed_.load(); }
  /// Waits for every thread; rethrows the first exception.
  void Join() {
    for (std::thread& t : threads_) {
      if (t.joinable()) t.join();
    }
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
};

/// Runs `body` on `n` threads and waits for them; rethrows the first exception.
template <class F>
void RunOnThreads(int n, F body) {
  Workers w(n, std::move(body));
  w.Join();
}

/// body(state, i) for i in [0, n) on up to `threads` threads, each with its own state from
/// make() (a scene, a workspace), indexes handed out in order as threads become free (the
/// load balances itself); rethrows the first exception once every thread has stopped.
template <class Make, class Body>
void ParallelFor(int threads, int n, Make make, Body body) {
  if (n <= 0) return;
  std::atomic<int> next{0};
  RunOnThreads(std::max(1, std::min(threads, n)), [&]() {
    auto state = make();
    for (int i; (i = next.fetch_add(1)) < n;) body(state, i);
  });
}

}  // namespace tvmmp::planner
