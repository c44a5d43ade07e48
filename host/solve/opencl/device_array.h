// DeviceArray: a device buffer of fixed-size elements whose capacity grows geometrically,
// within a memory budget shared by the arrays of one solver.
#pragma once

#include <algorithm>
#include <functional>
#include <string>

#include "cl/runtime.h"

namespace radiosity {

// The device memory a group of arrays may hold together. `refuse` is called (and must throw)
// with the bytes a growth would need in all when that exceeds `limit`.
struct DeviceMemoryBudget {
  size_t limit = 0;
  size_t in_use = 0;
  std::function<void(size_t needed, const std::string& what)> refuse;
};

class DeviceArray {
 public:
  DeviceArray(size_t element_bytes, std::string what, DeviceMemoryBudget& budget)
      : element_bytes_(element_bytes), what_(std::move(what)), budget_(&budget) {}

  // Room for `count` elements, keeping the first `keep` on the device (a copy there, nothing
  // through the host). Grows to at least twice the old capacity, so a run of growing rounds
  // moves each array O(log n) times; takes just `count` when doubling would break the budget.
  // Returns whether it reallocated.
  bool reserve(ClRuntime& runtime, size_t count, size_t keep) {
    if (count <= capacity_) return false;
    const size_t others = budget_->in_use - capacity_ * element_bytes_;
    size_t capacity = std::max(count, 2 * capacity_);
    if (others + capacity * element_bytes_ > budget_->limit) capacity = count;
    if (others + capacity * element_bytes_ > budget_->limit) {
      budget_->refuse(others + capacity * element_bytes_, what_);
    }
    cl::Buffer grown = runtime.allocate(capacity * element_bytes_, what_);
    keep = std::min(keep, capacity_);
    if (keep > 0) {
      CL_CHECK(runtime.queue().enqueueCopyBuffer(buffer_, grown, 0, 0, keep * element_bytes_));
    }
    buffer_ = grown;
    capacity_ = capacity;
    budget_->in_use = others + capacity * element_bytes_;
    return true;
  }

  const cl::Buffer& buffer() const { return buffer_; }
  operator const cl::Buffer&() const { return buffer_; }
  size_t capacity() const { return capacity_; }

 private:
  size_t element_bytes_;
  std::string what_;
  DeviceMemoryBudget* budget_;
  size_t capacity_ = 0;
  cl::Buffer buffer_;
};

}  // namespace radiosity
