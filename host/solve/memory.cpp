// Memory budget: refuse work that cannot fit, with the numbers, instead of failing mid-run.
#include "solve/memory.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "scene/input_error.h"

namespace radiosity {

size_t available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  size_t kilobytes = 0;
  std::string unit;
  while (meminfo >> key >> kilobytes >> unit) {
    if (key == "MemAvailable:") return kilobytes * 1024;
  }
  return 0;
}

std::string format_bytes(double bytes) {
  char text[32];
  if (bytes >= 1 << 30) {
    std::snprintf(text, sizeof text, "%.1f GiB", bytes / (1 << 30));
  } else {
    std::snprintf(text, sizeof text, "%.1f MiB", bytes / (1 << 20));
  }
  return text;
}

void require_memory(size_t bytes, const std::string& what, const std::string& advice) {
  const size_t available = available_memory_bytes();
  if (available == 0 || bytes <= kMemoryShare * available) return;
  throw InputError("", what + " needs " + format_bytes(bytes) + ", but only " +
                           format_bytes(available) + " of memory is available; " + advice);
}

}  // namespace radiosity
