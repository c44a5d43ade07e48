// DeviceSum: deterministic sums of float or float4 arrays on the device (reduce.cl's fixed
// tree).
#pragma once

#include <array>

#include "cl/runtime.h"

namespace radiosity {

class DeviceSum {
 public:
  // Scratch for sums of up to `count` values of `lanes` floats (1 or 4); larger sums grow it.
  DeviceSum(ClRuntime& runtime, size_t count, int lanes = 1);

  // The sum of values[0, count) of one float each, read back as one number (4 bytes).
  double operator()(const cl::Buffer& values, size_t count);
  // The sums of each lane of values[0, count) of four floats each (16 bytes read).
  std::array<double, 4> lanes(const cl::Buffer& values, size_t count);

 private:
  void reserve(size_t count);
  // The reduction passes; returns the scratch buffer whose first float is the sum.
  const cl::Buffer& reduce(const cl::Buffer& values, size_t count);

  ClRuntime& runtime_;
  cl::Kernel kernel_;
  int lanes_;
  size_t capacity_ = 0;
  cl::Buffer scratch_[2];
};

}  // namespace radiosity
