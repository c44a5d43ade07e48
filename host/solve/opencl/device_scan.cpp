// DeviceScan: exclusive prefix sums of uint, uint4 or uint8 arrays on the device (scan.cl).
#include "solve/opencl/device_scan.h"

#include <algorithm>

#include "cl/kernel_source.h"
#include "solve/opencl/kernel_setup.h"

namespace radiosity {

namespace {

// Values per block of scan_blocks: two per work-item.
constexpr size_t kBlock = 2 * kGroupSize;
// Up to this many blocks, each group of add_block_prefix sums the totals before its block
// (at most this many reads per group) instead of a recursive scan of them (more launches).
constexpr size_t kDirectBlocks = 2048;

}  // namespace

DeviceScan::DeviceScan(ClRuntime& runtime, int lanes)
    : runtime_(runtime), value_bytes_(lanes * sizeof(cl_uint)) {
  const std::string type = lanes == 1 ? "uint" : "uint" + std::to_string(lanes);
  const cl::Program program =
      runtime.build("scan", program_source("scan.cl"), group_options() + " -DSCAN_TYPE=" + type);
  scan_blocks_ = make_kernel(program, "scan_blocks");
  add_block_offsets_ = make_kernel(program, "add_block_offsets");
  add_block_prefix_ = make_kernel(program, "add_block_prefix");
}

void DeviceScan::operator()(const cl::Buffer& in, const cl::Buffer& out, size_t count) {
  scan(in, out, count, 0);
}

void DeviceScan::scan(const cl::Buffer& in, const cl::Buffer& out, size_t count, size_t depth) {
  const size_t blocks = std::max<size_t>(1, (count + kBlock - 1) / kBlock);
  if (levels_.size() <= depth) levels_.resize(depth + 1);
  Level& level = levels_[depth];
  if (level.capacity < blocks + 1) {
    level.capacity = std::max(blocks + 1, 2 * level.capacity);
    level.totals = runtime_.allocate(level.capacity * value_bytes_, "prefix-sum block totals");
    level.offsets = runtime_.allocate(level.capacity * value_bytes_, "prefix-sum block offsets");
  }
  const cl_uint n = static_cast<cl_uint>(count);
  set_args(scan_blocks_, 0, n, cl_int(blocks == 1), in, out, level.totals);
  runtime_.launch(scan_blocks_, "prefix_sum", cl::NDRange(blocks * kGroupSize),
                  cl::NDRange(kGroupSize));
  if (blocks == 1) return;
  if (blocks <= kDirectBlocks) {
    set_args(add_block_prefix_, 0, n, cl_uint(blocks), out, level.totals);
    runtime_.launch(add_block_prefix_, "prefix_sum", cl::NDRange(blocks * kGroupSize),
                    cl::NDRange(kGroupSize));
    return;
  }
  // The recursion may grow levels_ (moving `level`): keep the handles.
  const cl::Buffer totals = level.totals, offsets = level.offsets;
  scan(totals, offsets, blocks, depth + 1);
  set_args(add_block_offsets_, 0, n, out, offsets);
  runtime_.launch(add_block_offsets_, "prefix_sum", cl::NDRange(round_up(count + 1, kGroupSize)),
                  cl::NDRange(kGroupSize));
}

}  // namespace radiosity
