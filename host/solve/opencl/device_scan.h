// DeviceScan: exclusive prefix sums of uint arrays on the device (scan.cl).
#pragma once

#include <vector>

#include "cl/runtime.h"
#include "solve/opencl/device_array.h"
#include "solve/opencl/kernel_signatures.h"

namespace radiosity {

class DeviceScan {
 public:
  explicit DeviceScan(ClRuntime& runtime);

  // out[i] = in[0] + ... + in[i - 1] for i <= count, so out[count] is the total; `out` holds
  // count + 1 values. Enqueued only: nothing is read back.
  void operator()(const DeviceBuffer<cl_uint>& in, const DeviceBuffer<cl_uint>& out,
                  size_t count);

  // The same in two parts, for kernels that compute the values and scan them in the same launch
  // (block_scan.cl): they run in `blocks(count)` groups of kGroupSize, scan their block into
  // `out` and leave its total as STORE_BLOCK_TOTAL does (`single` when there is one block), in
  // block_totals(count); finish(out, count) then adds the totals before each block.
  static size_t blocks(size_t count);
  const DeviceBuffer<cl_uint>& block_totals(size_t count);
  void finish(const DeviceBuffer<cl_uint>& out, size_t count);

  // Lets go of the buffers the kernels hold from their last launch (BoundKernel::forget).
  void forget_arguments();

 private:
  // The block totals and their offsets at each level of the recursion.
  struct Level {
    DeviceBuffer<cl_uint> totals, offsets;
    size_t capacity = 0;
  };
  Level& level(size_t count, size_t depth);
  void scan(const DeviceBuffer<cl_uint>& in, const DeviceBuffer<cl_uint>& out, size_t count,
            size_t depth);
  void finish(const DeviceBuffer<cl_uint>& out, size_t count, size_t depth);

  ClRuntime& runtime_;
  BoundKernel<ScanBlocks> scan_blocks_;
  BoundKernel<AddBlockOffsets> add_block_offsets_;
  BoundKernel<AddBlockPrefix> add_block_prefix_;
  std::vector<Level> levels_;
};

}  // namespace radiosity
