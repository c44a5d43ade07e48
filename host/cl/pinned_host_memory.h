// PinnedHostMemory: host memory that a device copies into directly, for small reads that come
// back often, where a read into ordinary (pageable) memory may go through a staging copy of the
// driver's. The hierarchical solver reads its refine rounds' counts into one (docs/RESULTS.md
// has the device's idle time after such reads). The
// memory is that of a buffer made with CL_MEM_ALLOC_HOST_PTR and mapped once for the object's
// life, the way NVIDIA's OpenCL best practices guide obtains pinned memory.
#pragma once

#include <cstddef>
#include <string>

#include "cl/runtime.h"

namespace radiosity {

class PinnedHostMemory {
 public:
  // Throws InputError naming `what` when the device cannot allocate `bytes`.
  PinnedHostMemory(ClRuntime& runtime, size_t bytes, const std::string& what);
  ~PinnedHostMemory();
  PinnedHostMemory(const PinnedHostMemory&) = delete;
  PinnedHostMemory& operator=(const PinnedHostMemory&) = delete;

  void* data() const { return mapped_; }
  size_t size() const { return bytes_; }

 private:
  ClRuntime& runtime_;
  cl::Buffer buffer_;  // never used by kernels: it only owns the memory
  size_t bytes_;
  void* mapped_ = nullptr;
};

}  // namespace radiosity
