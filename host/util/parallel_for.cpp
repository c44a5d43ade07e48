// parallel_for: split an index range over threads; each index is handled exactly once.
#include "util/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace radiosity {

int thread_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(size_t count, int threads, size_t chunk,
                  const std::function<void(size_t, size_t)>& body) {
  chunk = std::max<size_t>(chunk, 1);
  const size_t workers = std::min<size_t>(thread_count(threads), (count + chunk - 1) / chunk);
  if (workers <= 1) {
    if (count > 0) body(0, count);
    return;
  }
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto work = [&] {
    try {
      for (size_t begin; (begin = next.fetch_add(chunk)) < count;) {
        body(begin, std::min(begin + chunk, count));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = count;
    }
  };
  std::vector<std::thread> pool;
  try {
    for (size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  } catch (const std::system_error&) {
    // No thread more could start (a process limit): those that did and this one do the rest.
  }
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace radiosity
