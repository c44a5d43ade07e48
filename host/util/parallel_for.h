// parallel_for: split an index range over threads; each index is handled exactly once.
#pragma once

#include <cstddef>
#include <functional>

namespace radiosity {

// The worker count for a requested count (0 or less: every hardware thread).
int thread_count(int requested);

// Calls body(begin, end) for consecutive chunks of [0, count), claimed dynamically by `threads`
// threads. Results that depend only on the index are therefore independent of scheduling.
void parallel_for(size_t count, int threads, size_t chunk,
                  const std::function<void(size_t begin, size_t end)>& body);

}  // namespace radiosity
