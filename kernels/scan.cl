// Exclusive prefix sums of uint values: the slots that compaction and child creation write to.
// Integer sums, so any order gives the same bits.
//
// A scan of `count` values is scan_blocks over blocks of 2 * SCAN_GROUP_SIZE, then either
// add_block_prefix (up to SCAN_DIRECT_BLOCKS blocks: each group sums the totals before its own)
// or the same scan over the block totals and add_block_offsets
// (host/solve/opencl/device_scan.cpp).

#include "shared/primitive_kernel_args.h"
#include "block_scan.cl"

// Scans each block in local memory (block_scan.cl) into `out` and writes its total to
// block_totals[group]; a scan of one block (`single`) writes it to out[count].
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void scan_blocks(
    PARAMS_OF(SCAN_BLOCKS_ARGS)) {
  __local uint block[SCAN_BLOCK];
  uint local_id = get_local_id(0);
  uint first = get_group_id(0) * SCAN_BLOCK + local_id;
  uint second = first + SCAN_GROUP_SIZE;
  block[local_id] = first < count ? in[first] : 0u;
  block[local_id + SCAN_GROUP_SIZE] = second < count ? in[second] : 0u;
  uint total = block_scan_uint(block);
  STORE_BLOCK_TOTAL(total, single, out, count, block_totals)
  if (first < count) out[first] = block[local_id];
  if (second < count) out[second] = block[local_id + SCAN_GROUP_SIZE];
}

// Adds each block's offset (the exclusive scan of the block totals, with the grand total after
// the last) and writes the grand total to out[count].
__kernel void add_block_offsets(PARAMS_OF(ADD_BLOCK_OFFSETS_ARGS)) {
  uint i = get_global_id(0);
  if (i < count) {
    out[i] += block_offsets[i / SCAN_BLOCK];
  } else if (i == count) {
    out[count] = block_offsets[(count + SCAN_BLOCK - 1) / SCAN_BLOCK];
  }
}

// Adds to each block the sum of the block totals before it, which its group adds up itself
// (few blocks: cheaper than a launch), and writes the grand total to out[count].
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void add_block_prefix(
    PARAMS_OF(ADD_BLOCK_PREFIX_ARGS)) {
  __local uint partial[SCAN_GROUP_SIZE];
  uint local_id = get_local_id(0);
  uint group = get_group_id(0);
  uint offset = blocks_before(group, block_totals, partial);
  uint first = group * SCAN_BLOCK + local_id;
  uint second = first + SCAN_GROUP_SIZE;
  if (first < count) out[first] += offset;
  if (second < count) out[second] += offset;
  if (group == blocks - 1 && local_id == 0) out[count] = offset + block_totals[group];
}
