// DeviceScan: exclusive prefix sums of uint arrays on the device (scan.cl).
#pragma once

#include <vector>

#include "cl/runtime.h"
#include "solve/opencl/device_array.h"

namespace radiosity {

class DeviceScan {
 public:
  explicit DeviceScan(ClRuntime& runtime);

  // out[i] = in[0] + ... + in[i - 1] for i <= count, so out[count] is the total; `out` holds
  // count + 1 values. Enqueued only: nothing is read back.
  void operator()(const cl::Buffer& in, const cl::Buffer& out, size_t count);

  // The same in two parts, for kernels that compute the values and scan them in the same launch
  // (block_scan.cl): they run in `blocks(count)` groups of kGroupSize, scan their block into
  // `out` and leave its total as STORE_BLOCK_TOTAL does (`single` when there is one block), in
  // block_totals(count); finish(out, count) then adds the totals before each block.
  static size_t blocks(size_t count);
  // The prefix sum of `in` into `out` as operator() computes it, but left to its consumer to
  // complete while there are few blocks: returns true when the consumer must add the totals of
  // the blocks before each value's (block_totals(count), as blocks_before of block_scan.cl
  // sums them), false when `out` is complete (one block, or too many to sum directly).
  bool partial(const cl::Buffer& in, const cl::Buffer& out, size_t count);
  const DeviceBuffer<cl_uint>& block_totals(size_t count);
  void finish(const cl::Buffer& out, size_t count);

 private:
  // The block totals and their offsets at each level of the recursion.
  struct Level {
    DeviceBuffer<cl_uint> totals, offsets;
    size_t capacity = 0;
  };
  Level& level(size_t count, size_t depth);
  void scan(const cl::Buffer& in, const cl::Buffer& out, size_t count, size_t depth);
  void finish(const cl::Buffer& out, size_t count, size_t depth);

  ClRuntime& runtime_;
  cl::Kernel scan_blocks_, add_block_offsets_, add_block_prefix_;
  std::vector<Level> levels_;
};

}  // namespace radiosity
