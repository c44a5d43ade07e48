// The exclusive prefix sum of one block of 2 * SCAN_GROUP_SIZE values in local memory, in place
// (Blelloch's up-sweep and down-sweep): the prefix sums of scan.cl and the kernels that scan
// what they compute (decide_links, hierarchy_refine.cl; hierarchy_merge.cl) share it. Every
// work-item of the group calls it; it returns the block's total. Integer sums: the same bits in
// any order.

#ifndef SCAN_GROUP_SIZE
#define SCAN_GROUP_SIZE 256
#endif
#define SCAN_BLOCK (2 * SCAN_GROUP_SIZE)

inline uint block_scan_uint(__local uint *block) {
  uint local_id = get_local_id(0);
  for (uint stride = 1; stride < SCAN_BLOCK; stride <<= 1) {
    barrier(CLK_LOCAL_MEM_FENCE);
    uint i = (local_id + 1) * 2 * stride - 1;
    if (i < SCAN_BLOCK) block[i] += block[i - stride];
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  uint total = block[SCAN_BLOCK - 1];
  barrier(CLK_LOCAL_MEM_FENCE);
  if (local_id == 0) block[SCAN_BLOCK - 1] = 0u;
  for (uint stride = SCAN_GROUP_SIZE; stride > 0; stride >>= 1) {
    barrier(CLK_LOCAL_MEM_FENCE);
    uint i = (local_id + 1) * 2 * stride - 1;
    if (i < SCAN_BLOCK) {
      uint left = block[i - stride];
      block[i - stride] = block[i];
      block[i] += left;
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  return total;
}

// Where a scan of `count` values leaves a block's total: after the values when there is one
// block (`single`), else in the block totals that the second pass adds (device_scan.cpp).
#define STORE_BLOCK_TOTAL(total, single, out, count, block_totals) \
  if (get_local_id(0) == 0) {                                      \
    if (single) {                                                  \
      (out)[count] = (total);                                      \
    } else {                                                       \
      (block_totals)[get_group_id(0)] = (total);                   \
    }                                                              \
  }

// Sums partial[0, size) into partial[0] by a tree of halving spans in a fixed order, so that
// float sums too are the same bits on every run. Every work-item of a group of `size` runs it
// after writing its partial[local_id]; work-item 0 may read the sum at once, the others after a
// barrier. A macro: the kernels sum uint, float and float8.
#define GROUP_TREE_SUM(partial, local_id, size)                                 \
  for (int span = (size) / 2; span > 0; span >>= 1) {                           \
    barrier(CLK_LOCAL_MEM_FENCE);                                               \
    if ((local_id) < span) (partial)[local_id] += (partial)[(local_id) + span]; \
  }

// The sum of block_totals[0, block): what a consumer of a scan's first pass adds to the values
// of `block`, summed by its whole work-group (of SCAN_GROUP_SIZE; every work-item calls it and
// gets the sum) in `partial`, in a fixed tree.
inline uint blocks_before(uint block, __global const uint *block_totals, __local uint *partial) {
  uint local_id = get_local_id(0);
  uint sum = 0;
  for (uint b = local_id; b < block; b += SCAN_GROUP_SIZE) sum += block_totals[b];
  partial[local_id] = sum;
  GROUP_TREE_SUM(partial, local_id, SCAN_GROUP_SIZE);
  barrier(CLK_LOCAL_MEM_FENCE);
  return partial[0];
}
