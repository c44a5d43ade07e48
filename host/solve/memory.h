// Memory budget: refuse work that cannot fit, with the numbers, instead of failing mid-run.
#pragma once

#include <cstddef>
#include <string>

namespace radiosity {

// Bytes the system reports as available (MemAvailable), or 0 when unknown.
size_t available_memory_bytes();

// Throws InputError naming `what`, the bytes needed and the bytes available when `bytes` is
// more than kMemoryShare of what is available. `advice` says what to do instead.
constexpr double kMemoryShare = 0.8;
void require_memory(size_t bytes, const std::string& what, const std::string& advice);

std::string format_bytes(double bytes);

}  // namespace radiosity
