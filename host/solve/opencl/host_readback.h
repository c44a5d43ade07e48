// HostReadback: host memory the driver allocates (and may pin) as the target of a solver's small
// blocking reads. Some drivers copy a read into ordinary host memory through a pinned buffer of
// their own; reading into this one saves that step on each of the hundreds of reads of a solve.
#pragma once

#include "cl/runtime.h"

namespace radiosity {

class HostReadback {
 public:
  HostReadback(ClRuntime& runtime, size_t bytes) : queue_(runtime.queue()) {
    buffer_ = runtime.allocate(bytes, "host readback", CL_MEM_ALLOC_HOST_PTR | CL_MEM_READ_WRITE);
    cl_int status = CL_SUCCESS;
    data_ = queue_.enqueueMapBuffer(buffer_, CL_TRUE, CL_MAP_READ | CL_MAP_WRITE, 0, bytes, nullptr,
                                    nullptr, &status);
    CL_CHECK(status);
  }
  ~HostReadback() {
    queue_.enqueueUnmapMemObject(buffer_, data_);
    queue_.finish();
  }
  HostReadback(const HostReadback&) = delete;
  HostReadback& operator=(const HostReadback&) = delete;

  // Reads `bytes` from the start of `from` (blocking); returns where they are.
  template <typename T>
  const T* read(const cl::Buffer& from, size_t bytes) {
    CL_CHECK(queue_.enqueueReadBuffer(from, CL_TRUE, 0, bytes, data_));
    return static_cast<const T*>(data_);
  }

 private:
  cl::CommandQueue queue_;
  cl::Buffer buffer_;
  void* data_ = nullptr;
};

}  // namespace radiosity
