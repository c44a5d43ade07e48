#include "cl/pinned_host_memory.h"

namespace radiosity {

PinnedHostMemory::PinnedHostMemory(ClRuntime& runtime, size_t bytes, const std::string& what)
    : runtime_(runtime),
      buffer_(runtime.allocate(bytes, what, CL_MEM_READ_WRITE | CL_MEM_ALLOC_HOST_PTR)),
      bytes_(bytes) {
  cl_int status = CL_SUCCESS;
  mapped_ = runtime_.queue().enqueueMapBuffer(buffer_, CL_TRUE, CL_MAP_READ | CL_MAP_WRITE, 0,
                                              bytes_, nullptr, nullptr, &status);
  CL_CHECK(status);
}

PinnedHostMemory::~PinnedHostMemory() {
  // Errors are not thrown from here: the context releases the buffer, mapped or not.
  cl::Event unmapped;
  if (runtime_.queue().enqueueUnmapMemObject(buffer_, mapped_, nullptr, &unmapped) == CL_SUCCESS) {
    unmapped.wait();
  }
}

}  // namespace radiosity
