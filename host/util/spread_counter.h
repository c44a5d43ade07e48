// SpreadCounter: a count that many threads add to, in slots of their own cache line.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>

namespace radiosity {

// Threads add under a key (the row or node they work on), and keys fall into different slots,
// so threads working on different keys seldom write the same cache line; total() sums the slots.
class SpreadCounter {
 public:
  void add(size_t key) { slots_[key % kSlots].count.fetch_add(1, std::memory_order_relaxed); }
  long long total() const {
    long long sum = 0;
    for (const Slot& slot : slots_) sum += slot.count.load(std::memory_order_relaxed);
    return sum;
  }

 private:
  static constexpr size_t kSlots = 64;
  struct alignas(64) Slot {
    std::atomic<long long> count{0};
  };
  std::array<Slot, kSlots> slots_;
};

}  // namespace radiosity
