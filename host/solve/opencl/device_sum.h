// DeviceSum: deterministic sums of float arrays on the device (reduce.cl's fixed tree).
#pragma once

#include "cl/runtime.h"

namespace radiosity {

class DeviceSum {
 public:
  // Scratch for sums of up to `count` values; larger sums grow it.
  DeviceSum(ClRuntime& runtime, size_t count);

  // The sum of values[0, count), read back as one number (4 bytes).
  double operator()(const cl::Buffer& values, size_t count);

 private:
  void reserve(size_t count);
  // The reduction passes; returns the scratch buffer whose first float is the sum.
  const cl::Buffer& reduce(const cl::Buffer& values, size_t count);

  ClRuntime& runtime_;
  cl::Kernel kernel_;
  size_t capacity_ = 0;
  cl::Buffer scratch_[2];
};

}  // namespace radiosity
