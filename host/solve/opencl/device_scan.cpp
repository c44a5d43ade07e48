// DeviceScan: exclusive prefix sums of uint arrays on the device (scan.cl).
#include "solve/opencl/device_scan.h"

#include <algorithm>

#include "cl/kernel_source.h"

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
  scan_blocks_ = BoundKernel<ScanBlocks>(program);
  add_block_offsets_ = BoundKernel<AddBlockOffsets>(program);
  add_block_prefix_ = BoundKernel<AddBlockPrefix>(program);
}

void DeviceScan::operator()(const DeviceBuffer<cl_uint>& in, const DeviceBuffer<cl_uint>& out,
                            size_t count) {
  scan(in, out, count, 0);
}

size_t DeviceScan::blocks(size_t count) {
  return std::max<size_t>(1, (count + kBlock - 1) / kBlock);
}

const DeviceBuffer<cl_uint>& DeviceScan::block_totals(size_t count) {
  return level(count, 0).totals;
}

void DeviceScan::finish(const DeviceBuffer<cl_uint>& out, size_t count) { finish(out, count, 0); }

void DeviceScan::forget_arguments() {
  scan_blocks_.forget();
  add_block_offsets_.forget();
  add_block_prefix_.forget();
}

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

void DeviceScan::scan(const DeviceBuffer<cl_uint>& in, const DeviceBuffer<cl_uint>& out,
                      size_t count, size_t depth) {
  const size_t block_count = blocks(count);
  scan_blocks_.set<ScanBlocks::count>(static_cast<cl_uint>(count))
      .set<ScanBlocks::single>(cl_int(block_count == 1))
      .set<ScanBlocks::in>(in)
      .set<ScanBlocks::out>(out)
      .set<ScanBlocks::block_totals>(level(count, depth).totals)
      .launch(runtime_, block_count * kGroupSize);
  finish(out, count, depth);
}

void DeviceScan::finish(const DeviceBuffer<cl_uint>& out, size_t count, size_t depth) {
  const size_t block_count = blocks(count);
  if (block_count == 1) return;
  const cl_uint n = static_cast<cl_uint>(count);
  // The recursion may grow levels_ (moving the level): keep the handles.
  const DeviceBuffer<cl_uint> totals = level(count, depth).totals;
  const DeviceBuffer<cl_uint> offsets = level(count, depth).offsets;
  if (block_count <= kDirectBlocks) {
    add_block_prefix_.set<AddBlockPrefix::count>(n)
        .set<AddBlockPrefix::blocks>(cl_uint(block_count))
        .set<AddBlockPrefix::out>(out)
        .set<AddBlockPrefix::block_totals>(totals)
        .launch(runtime_, block_count * kGroupSize);
    return;
  }
  scan(totals, offsets, block_count, depth + 1);
  add_block_offsets_.set<AddBlockOffsets::count>(n)
      .set<AddBlockOffsets::out>(out)
      .set<AddBlockOffsets::block_offsets>(offsets)
      .launch(runtime_, round_up(count + 1, kGroupSize));
}

}  // namespace radiosity
