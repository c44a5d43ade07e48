// DeviceSum: deterministic sums of float or float4 arrays on the device (reduce.cl's fixed
// tree).
#pragma once

#include <array>
#include <type_traits>

#include "cl/runtime.h"
#include "solve/opencl/device_array.h"
#include "solve/opencl/kernel_signatures.h"

namespace radiosity {

// T is cl_float (one sum, reduce_sum) or cl_float4 (each lane its own sum, reduce_sum4).
template <typename T>
class DeviceSum {
  static_assert(std::is_same_v<T, cl_float> || std::is_same_v<T, cl_float4>,
                "DeviceSum sums float or float4 values");

 public:
  static constexpr bool kFourLanes = std::is_same_v<T, cl_float4>;
  // One number, or the sums of the four lanes.
  using Sum = std::conditional_t<kFourLanes, std::array<double, 4>, double>;

  // Scratch for sums of up to `count` values; larger sums grow it.
  DeviceSum(ClRuntime& runtime, size_t count);

  // The sum of values[0, count), read back (4 or 16 bytes).
  Sum operator()(const DeviceBuffer<T>& values, size_t count);

 private:
  using Signature = std::conditional_t<kFourLanes, ReduceSum4, ReduceSum>;

  void reserve(size_t count);
  // The reduction passes; returns the scratch buffer whose first value is the sum.
  const DeviceBuffer<T>& reduce(const DeviceBuffer<T>& values, size_t count);

  ClRuntime& runtime_;
  BoundKernel<Signature> kernel_;
  size_t capacity_ = 0;
  DeviceBuffer<T> scratch_[2];
};

extern template class DeviceSum<cl_float>;
extern template class DeviceSum<cl_float4>;

}  // namespace radiosity
