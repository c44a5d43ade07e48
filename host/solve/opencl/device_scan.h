// DeviceScan: exclusive prefix sums of uint, uint4 or uint8 arrays on the device (scan.cl).
#pragma once

#include <vector>

#include "cl/runtime.h"

namespace radiosity {

class DeviceScan {
 public:
  // `lanes` 1: uint values; 4 or 8: uint4 or uint8 values (independent sums at once).
  DeviceScan(ClRuntime& runtime, int lanes);

  // out[i] = in[0] + ... + in[i - 1] for i <= count, so out[count] is the total; `out` holds
  // count + 1 values. Enqueued only: nothing is read back.
  void operator()(const cl::Buffer& in, const cl::Buffer& out, size_t count);

 private:
  // The block totals and their offsets at each level of the recursion.
  struct Level {
    cl::Buffer totals, offsets;
    size_t capacity = 0;
  };
  void scan(const cl::Buffer& in, const cl::Buffer& out, size_t count, size_t depth);

  ClRuntime& runtime_;
  size_t value_bytes_;
  cl::Kernel scan_blocks_, add_block_offsets_, add_block_prefix_;
  std::vector<Level> levels_;
};

}  // namespace radiosity
