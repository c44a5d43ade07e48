// DeviceArray: a device buffer of fixed-size elements whose capacity grows geometrically.
#pragma once

#include <algorithm>
#include <string>

#include "cl/runtime.h"

namespace radiosity {

class DeviceArray {
 public:
  DeviceArray(size_t element_bytes, std::string what)
      : element_bytes_(element_bytes), what_(std::move(what)) {}

  // Room for `count` elements, keeping the first `keep` on the device (a copy there, nothing
  // through the host). Grows to at least twice the old capacity, so a run of growing rounds
  // moves each array O(log n) times. Returns whether it reallocated.
  bool reserve(ClRuntime& runtime, size_t count, size_t keep) {
    if (count <= capacity_) return false;
    const size_t capacity = std::max(count, 2 * capacity_);
    cl::Buffer grown = runtime.allocate(capacity * element_bytes_, what_);
    keep = std::min(keep, capacity_);
    if (keep > 0) {
      CL_CHECK(runtime.queue().enqueueCopyBuffer(buffer_, grown, 0, 0, keep * element_bytes_));
    }
    buffer_ = grown;
    capacity_ = capacity;
    return true;
  }

  const cl::Buffer& buffer() const { return buffer_; }
  operator const cl::Buffer&() const { return buffer_; }
  size_t capacity() const { return capacity_; }
  size_t element_bytes() const { return element_bytes_; }

 private:
  size_t element_bytes_;
  std::string what_;
  size_t capacity_ = 0;
  cl::Buffer buffer_;
};

}  // namespace radiosity
