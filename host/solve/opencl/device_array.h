// DeviceArray<T>: a device buffer of T elements whose capacity grows geometrically, within a
// memory budget shared by the arrays of one solver; DeviceBuffer<T>, one of fixed size. Kernel
// arguments take them by their element type (kernel_binding.h).
#pragma once

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "cl/runtime.h"

namespace radiosity {

// The device memory a group of arrays may hold together. `refuse` is called (and must throw)
// with the bytes a growth would need in all when that exceeds `limit`.
struct DeviceMemoryBudget {
  size_t limit = 0;
  size_t in_use = 0;
  std::function<void(size_t needed, const std::string& what)> refuse;

  // The buffers that growth replaced, held until release_retired(): on some drivers (NVIDIA)
  // a release waits for the device to finish its queue, so their owner releases them once its
  // work is done (the hierarchical solver after its result's download; held until then, they
  // take at most as much memory again as the arrays that grew). Their bytes count against
  // `limit` until then; a growth that would not fit beside them releases them first.
  std::vector<cl::Buffer> retired;
  size_t retired_bytes = 0;
  // The bytes of buffers a growth in progress will retire (claimed, not yet replaced).
  size_t pending_bytes = 0;
  // Called before the retired buffers go, to drop other references to them (kernels that keep
  // their arguments), so that their memory goes with them.
  std::function<void()> before_release;
  void release_retired() {
    if (before_release) before_release();
    retired.clear();
    retired_bytes = 0;
  }
};

class GrowingBuffer;

// Room for `count` elements of `array`, its first `keep` kept.
struct ArrayRoom {
  GrowingBuffer* array;
  size_t count;
  size_t keep;
};

// Grows each array of `rooms` that lacks its room, each into its own allocation (sub-buffers of
// one allocation made growth slower: docs/HIERARCHICAL_DEVICE.md, "Buffers"). The budget is
// claimed for all before any allocation. The kept elements are copied on the device, nothing
// through the host.
// Returns whether any array moved.
bool reserve_together(ClRuntime& runtime, std::initializer_list<ArrayRoom> rooms);

// The untyped part of DeviceArray: capacity, growth and the budget, by element bytes.
class GrowingBuffer {
 public:
  GrowingBuffer(size_t element_bytes, std::string what, DeviceMemoryBudget& budget)
      : element_bytes_(element_bytes), what_(std::move(what)), budget_(&budget) {}

  // Room for `count` elements, keeping the first `keep` (see reserve_together).
  bool reserve(ClRuntime& runtime, size_t count, size_t keep);

  const cl::Buffer& buffer() const { return buffer_; }
  operator const cl::Buffer&() const { return buffer_; }
  size_t capacity() const { return capacity_; }
  size_t element_bytes() const { return element_bytes_; }

 private:
  friend bool reserve_together(ClRuntime& runtime, std::initializer_list<ArrayRoom> rooms);

  // The capacity a growth to `count` takes, counted in the budget: at least twice the old one,
  // so a run of growing rounds moves each array O(log n) times; just `count` when doubling
  // would break the budget.
  size_t claim(size_t count);
  // Takes `grown` (of `capacity` elements) as the array, with the first `keep` elements copied
  // over on the device; the buffer it replaces is retired (DeviceMemoryBudget).
  void adopt(ClRuntime& runtime, const cl::Buffer& grown, size_t capacity, size_t keep);

  size_t element_bytes_;
  std::string what_;
  DeviceMemoryBudget* budget_;
  size_t capacity_ = 0;
  cl::Buffer buffer_;
};

// A buffer of a fixed number of T values.
template <typename T>
class DeviceBuffer {
 public:
  using value_type = T;
  DeviceBuffer() = default;
  DeviceBuffer(ClRuntime& runtime, size_t count, const std::string& what)
      : buffer_(runtime.allocate(count * sizeof(T), what)) {}
  // A buffer of T values made elsewhere (uploaded, say).
  explicit DeviceBuffer(cl::Buffer buffer) : buffer_(std::move(buffer)) {}

  const cl::Buffer& buffer() const { return buffer_; }
  operator const cl::Buffer&() const { return buffer_; }

 private:
  cl::Buffer buffer_;
};

// An element holds `values_per_element` values of T (a node's four corners, say): the kernels
// see a T array.
template <typename T>
class DeviceArray : public GrowingBuffer {
 public:
  using value_type = T;
  DeviceArray(std::string what, DeviceMemoryBudget& budget, size_t values_per_element = 1)
      : GrowingBuffer(values_per_element * sizeof(T), std::move(what), budget) {}

  // Its present allocation as a buffer of T values (for code that takes either kind; a growth
  // replaces the allocation).
  operator DeviceBuffer<T>() const { return DeviceBuffer<T>(buffer()); }
};

}  // namespace radiosity
