// A fixed pool of worker threads for data-parallel loops (one call at a time).
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rl {

class ThreadPool {
 public:
  /// `threads` >= 1 workers including the calling thread (threads - 1 are spawned).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  /// Calls fn(begin, end) on contiguous, fixed chunks of [0, n) in parallel and waits for
  /// all of them. The chunking depends only on n and size(), never on timing. If a chunk
  /// throws, the first exception is rethrown here after every chunk has finished.
  void ParallelFor(int n, const std::function<void(int, int)>& fn);

 private:
  void Work(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;  // the first exception a worker's chunk threw
};

}  // namespace rl
