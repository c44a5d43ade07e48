// Memory budget: refuse work that cannot fit, with the numbers, instead of failing mid-run.
#pragma once

#include <cstddef>
#include <string>

namespace radiosity {

// What this process can still allocate: the least of the system's MemAvailable, the headroom
// under the address-space and data-segment limits (ulimit -v, ulimit -d) and under the memory
// limit of its cgroup and the cgroups above it (v2 memory.max, v1 memory.limit_in_bytes).
struct MemoryBudget {
  size_t bytes = 0;        // 0: nothing could be read
  std::string limited_by;  // which is the least: "(MemAvailable)", "under the ... limit"
};
MemoryBudget memory_budget();

// memory_budget().bytes.
size_t available_memory_bytes();

// Throws InputError naming `what`, the bytes needed and the bytes available when `bytes` is
// more than kMemoryShare of what is available. `advice` says what to do instead.
constexpr double kMemoryShare = 0.8;
void require_memory(size_t bytes, const std::string& what, const std::string& advice);

}  // namespace radiosity
