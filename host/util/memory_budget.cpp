// Memory budget: refuse work that cannot fit, with the numbers, instead of failing mid-run.
#include "util/memory_budget.h"

#include <sys/resource.h>

#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "util/byte_format.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

// cgroup v1 writes "no limit" as a number near 2^63.
constexpr size_t kNoCgroupLimit = size_t(1) << 60;

// The value after `key` in a "Key: value kB" file (/proc/meminfo, /proc/self/status), in bytes.
std::optional<size_t> kilobytes_field(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream fields(line.substr(key.size()));
    size_t kilobytes = 0;
    if (fields >> kilobytes) return kilobytes * 1024;
  }
  return std::nullopt;
}

std::optional<size_t> number_in(const std::string& path) {
  std::ifstream in(path);
  size_t value = 0;
  if (in >> value) return value;
  return std::nullopt;  // missing, or "max"
}

void consider(MemoryBudget& budget, size_t bytes, const std::string& source) {
  if (budget.bytes == 0 || bytes < budget.bytes) budget = {bytes, source};
}

// The headroom under a resource limit, less what the process already holds against it.
void consider_rlimit(MemoryBudget& budget, int resource, const std::string& status_key,
                     const std::string& source) {
  rlimit limit{};
  if (getrlimit(resource, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  const size_t used = kilobytes_field("/proc/self/status", status_key).value_or(0);
  const size_t cap = static_cast<size_t>(limit.rlim_cur);
  consider(budget, cap > used ? cap - used : 1, source);
}

// Each cgroup from the process's own up to the root of the hierarchy mounted at `root`.
void consider_cgroups(MemoryBudget& budget, const std::string& root, const std::string& own,
                      const std::string& limit_file, const std::string& usage_file) {
  for (std::string path = own;; path = path.substr(0, path.find_last_of('/'))) {
    const std::string dir = root + path;
    const std::optional<size_t> limit = number_in(dir + "/" + limit_file);
    if (limit && *limit < kNoCgroupLimit) {
      const size_t used = number_in(dir + "/" + usage_file).value_or(0);
      consider(budget, *limit > used ? *limit - used : 1,
               "under the memory limit of cgroup " + (path.empty() ? "/" : path));
    }
    if (path.empty()) break;
  }
}

// /proc/self/cgroup: "0::/path" (v2), "N:memory:/path" (v1's memory controller).
void consider_cgroup_limits(MemoryBudget& budget) {
  std::ifstream in("/proc/self/cgroup");
  for (std::string line; std::getline(in, line);) {
    const size_t first = line.find(':');
    const size_t second = line.find(':', first + 1);
    if (first == std::string::npos || second == std::string::npos) continue;
    const std::string controllers = line.substr(first + 1, second - first - 1);
    std::string path = line.substr(second + 1);
    if (path == "/") path.clear();
    if (controllers.empty()) {
      consider_cgroups(budget, "/sys/fs/cgroup", path, "memory.max", "memory.current");
    } else if (controllers == "memory") {
      consider_cgroups(budget, "/sys/fs/cgroup/memory", path, "memory.limit_in_bytes",
                       "memory.usage_in_bytes");
    }
  }
}

}  // namespace

MemoryBudget memory_budget() {
  MemoryBudget budget;
  if (const std::optional<size_t> available = kilobytes_field("/proc/meminfo", "MemAvailable:")) {
    consider(budget, *available, "(MemAvailable)");
  }
  consider_rlimit(budget, RLIMIT_AS, "VmSize:", "under the address-space limit (ulimit -v)");
  consider_rlimit(budget, RLIMIT_DATA, "VmData:", "under the data-segment limit (ulimit -d)");
  consider_cgroup_limits(budget);
  return budget;
}

size_t available_memory_bytes() { return memory_budget().bytes; }

void require_memory(size_t bytes, const std::string& what, const std::string& advice) {
  const MemoryBudget budget = memory_budget();
  if (budget.bytes == 0 || bytes <= kMemoryShare * budget.bytes) return;
  throw InputError("", what + " needs " + format_bytes(bytes) + ", but only " +
                           format_bytes(budget.bytes) + " of memory is available " +
                           budget.limited_by + "; " + advice);
}

}  // namespace radiosity
