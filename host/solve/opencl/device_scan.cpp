// DeviceScan: exclusive prefix sums of uint arrays on the device (scan.cl).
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

DeviceScan::DeviceScan(ClRuntime& runtime) : runtime_(runtime) {
  const cl::Program program = runtime.build("scan", program_source("scan.cl"), group_options());
  scan_blocks_ = make_kernel(program, "scan_blocks");
  add_block_offsets_ = make_kernel(program, "add_block_offsets");
  add_block_prefix_ = make_kernel(program, "add_block_prefix");
}

void DeviceScan::operator()(const cl::Buffer& in, const cl::Buffer& out, size_t count) {
  scan(in, out, count, 0);
}

size_t DeviceScan::blocks(size_t count) {
  return std::max<size_t>(1, (count + kBlock - 1) / kBlock);
}

bool DeviceScan::partial(const cl::Buffer& in, const cl::Buffer& out, size_t count) {
  const size_t block_count = blocks(count);
  set_args(scan_blocks_, 0, static_cast<cl_uint>(count), cl_int(block_count == 1), in, out,
           level(count, 0).totals.buffer());
  runtime_.launch(scan_blocks_, "prefix_sum", cl::NDRange(block_count * kGroupSize),
                  cl::NDRange(kGroupSize));
  if (block_count == 1) return false;
  if (block_count <= kDirectBlocks) return true;
  finish(out, count, 0);
  return false;
}

const DeviceBuffer<cl_uint>& DeviceScan::block_totals(size_t count) {
  return level(count, 0).totals;
}

void DeviceScan::finish(const cl::Buffer& out, size_t count) { finish(out, count, 0); }

DeviceScan::Level& DeviceScan::level(size_t count, size_t depth) {
  const size_t block_count = blocks(count);
  if (levels_.size() <= depth) levels_.resize(depth + 1);
  Level& level = levels_[depth];
  if (level.capacity < block_count + 1) {
    level.capacity = std::max(block_count + 1, 2 * level.capacity);
    level.totals = DeviceBuffer<cl_uint>(runtime_, level.capacity, "prefix-sum block totals");
    level.offsets = DeviceBuffer<cl_uint>(runtime_, level.capacity, "prefix-sum block offsets");
  }
  return level;
}

void DeviceScan::scan(const cl::Buffer& in, const cl::Buffer& out, size_t count, size_t depth) {
  const size_t block_count = blocks(count);
  set_args(scan_blocks_, 0, static_cast<cl_uint>(count), cl_int(block_count == 1), in, out,
           level(count, depth).totals.buffer());
  runtime_.launch(scan_blocks_, "prefix_sum", cl::NDRange(block_count * kGroupSize),
                  cl::NDRange(kGroupSize));
  finish(out, count, depth);
}

void DeviceScan::finish(const cl::Buffer& out, size_t count, size_t depth) {
  const size_t block_count = blocks(count);
  if (block_count == 1) return;
  const cl_uint n = static_cast<cl_uint>(count);
  // The recursion may grow levels_ (moving the level): keep the handles.
  const cl::Buffer totals = level(count, depth).totals.buffer();
  const cl::Buffer offsets = level(count, depth).offsets.buffer();
  if (block_count <= kDirectBlocks) {
    set_args(add_block_prefix_, 0, n, cl_uint(block_count), out, totals);
    runtime_.launch(add_block_prefix_, "prefix_sum", cl::NDRange(block_count * kGroupSize),
                    cl::NDRange(kGroupSize));
    return;
  }
  scan(totals, offsets, block_count, depth + 1);
  set_args(add_block_offsets_, 0, n, out, offsets);
  runtime_.launch(add_block_offsets_, "prefix_sum", cl::NDRange(round_up(count + 1, kGroupSize)),
                  cl::NDRange(kGroupSize));
}

}  // namespace radiosity
