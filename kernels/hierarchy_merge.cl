// The links an iteration's refine rounds added, merged into the link arrays grouped by receiver
// once the rounds end (host/solve/opencl/device_merge.cpp), so that a round touches
// only the links it makes and the whole arrays move once per iteration. Node n's next segment
// holds its kept links in their old order, then the links added to it ordered by sender: the
// same arrays every run, whatever order the rounds added them in.
//
// The rounds number the added links of each receiver as they add them, in any order
// (replace_links, hierarchy_links.cl, counting them in `arrivals`), and the oracle of its
// first round scans the kept flags of the links block by block (decide_links,
// hierarchy_refine.cl). scan_merged_sizes gives each node's next segment size
// and scans those by blocks; scatter_merged completes the segment starts, moves the kept links
// and files the added ones by receiver; order_arrivals puts each added link at its rank by
// sender among its receiver's.

#include "shared/hierarchy_kernel_args.h"
#include "shared/hierarchical_link.h"
#include "block_scan.cl"
#include "hierarchy_oracle.cl"

// The kept links of [from, to) (from <= to), from decide_links' blocks: their own exclusive
// prefix sums (kept_scan) and their totals (kept_totals).
inline uint kept_between(uint from, uint to, __global const uint *kept_scan,
                         __global const uint *kept_totals) {
  // Unsigned: the difference may wrap while blocks lie between, and the totals unwrap it.
  uint between = kept_scan[to] - kept_scan[from];
  for (uint b = from / SCAN_BLOCK; b < to / SCAN_BLOCK; ++b) between += kept_totals[b];
  return between;
}

// The kept links of node n's segment.
inline uint kept_of(int n, __global const int *link_begin, __global const int *link_count_of,
                    __global const uint *kept_scan, __global const uint *kept_totals) {
  uint begin = (uint)link_begin[n];
  return kept_between(begin, begin + (uint)link_count_of[n], kept_scan, kept_totals);
}

// The next segment sizes of nodes [0, node_count), kept links plus arrivals, into next_count,
// each block of them scanned in the same launch into segment_scan, with the blocks' totals:
// the first pass of the prefix sum that gives the next segment starts, which scatter_merged
// completes (or, with very many blocks, DeviceScan::finish before it). The arrivals are zeroed
// for the next merge.
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void scan_merged_sizes(
    PARAMS_OF(SCAN_MERGED_SIZES_ARGS)) {
  __local uint block[SCAN_BLOCK];
  uint local_id = get_local_id(0);
  uint first = get_group_id(0) * SCAN_BLOCK + local_id;
  uint second = first + SCAN_GROUP_SIZE;
  for (int part = 0; part < 2; ++part) {
    uint n = part ? second : first;
    uint size = 0;
    if (n < node_count) {
      size = kept_of(n, link_begin, link_count_of, kept_scan, kept_totals) + arrivals[n];
      arrivals[n] = 0;
      next_count[n] = (int)size;
    }
    block[local_id + part * SCAN_GROUP_SIZE] = size;
  }
  uint total = block_scan_uint(block);
  if (local_id == 0) block_totals[get_group_id(0)] = total;
  if (first < node_count) segment_scan[first] = block[local_id];
  if (second < node_count) segment_scan[second] = block[local_id + SCAN_GROUP_SIZE];
}

// Blocks of scan_merged_sizes whose totals scatter_merged scans itself (in local memory).
#ifndef SCATTER_SCANNED_BLOCKS
#define SCATTER_SCANNED_BLOCKS 2048
#endif
#define TOTALS_PER_RUN (SCATTER_SCANNED_BLOCKS / SCAN_BLOCK)
#if SCATTER_SCANNED_BLOCKS < SCAN_BLOCK || SCATTER_SCANNED_BLOCKS % SCAN_BLOCK != 0
#error "scan_totals sums SCAN_BLOCK runs of whole TOTALS_PER_RUN"
#endif

// The exclusive prefix sum of totals[0, count) into offsets[0, count] (the grand total last),
// count <= SCATTER_SCANNED_BLOCKS, by the whole work-group: each of SCAN_BLOCK runs of
// TOTALS_PER_RUN totals summed, the runs scanned (block_scan_uint), then each run's own prefixes.
// Integer sums: the same in every group.
inline void scan_totals(uint count, __global const uint *totals, __local uint *runs,
                        __local uint *offsets) {
  uint local_id = get_local_id(0);
  for (uint part = 0; part < 2; ++part) {
    uint run = local_id + part * SCAN_GROUP_SIZE;
    uint sum = 0;
    for (uint t = run * TOTALS_PER_RUN; t < min(count, (run + 1) * TOTALS_PER_RUN); ++t) {
      sum += totals[t];
    }
    runs[run] = sum;
  }
  uint total = block_scan_uint(runs);
  for (uint part = 0; part < 2; ++part) {
    uint run = local_id + part * SCAN_GROUP_SIZE;
    uint offset = runs[run];
    for (uint t = run * TOTALS_PER_RUN; t < min(count, (run + 1) * TOTALS_PER_RUN); ++t) {
      offsets[t] = offset;
      offset += totals[t];
    }
  }
  if (local_id == 0) offsets[count] = total;
  barrier(CLK_LOCAL_MEM_FENCE);
}

// Where node n's next segment starts: its block's scan plus the blocks before (scan_totals).
inline uint segment_start(int n, __global const uint *segment_scan, int segment_blocks,
                          __local const uint *offsets) {
  return segment_scan[n] + (segment_blocks > 0 ? offsets[(uint)n / SCAN_BLOCK] : 0u);
}

// The next segment starts, segment_scan completed (with segment_blocks > 0 each group adds the
// scanned totals of the blocks before, scan_totals; with 0 it is complete already), written by
// the first node_count + 1 work-items to next_begin (the next link count last); the kept links
// of [0, link_count) moved to their receivers' next segments in order; and each added link
// filed by its arrival number after its receiver's kept links, in merge_order (its index in
// the added arrays), for order_arrivals. The first work-item clears the count of added links
// for the next iteration. Launched over max(link_count, added_count, node_count + 1).
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void scatter_merged(
    PARAMS_OF(SCATTER_MERGED_ARGS)) {
  __local uint runs[SCAN_BLOCK];
  __local uint offsets[SCATTER_SCANNED_BLOCKS + 1];
  // Every group passes the scan's barriers, scanning nothing when segment_scan is complete.
  scan_totals((uint)segment_blocks, segment_totals, runs, offsets);
  int k = get_global_id(0);
  if (k < node_count) next_begin[k] = (int)segment_start(k, segment_scan, segment_blocks, offsets);
  if (k == node_count) {
    next_begin[k] = (int)(segment_blocks > 0 ? offsets[segment_blocks] : segment_scan[node_count]);
  }
  if (k == 0) round_counts[ROUND_ADDED_AT] = 0;
  if (k < link_count && link_decisions[k] == HR_KEEP) {
    int r = link_receivers[k];
    uint slot = segment_start(r, segment_scan, segment_blocks, offsets) +
                kept_between((uint)link_begin[r], (uint)k, kept_scan, kept_totals);
    next_receivers[slot] = r;
    next_senders[slot] = link_senders[k];
    next_form_factors[slot] = link_form_factors[k];
    next_visibilities[slot] = link_visibilities[k];
  }
  if (k < added_count) {
    int r = added_receivers[k];
    uint first_arrival = segment_start(r, segment_scan, segment_blocks, offsets) +
                         kept_of(r, link_begin, link_count_of, kept_scan, kept_totals);
    merge_order[first_arrival + arrival_numbers[k]] = k;
  }
}

// Each added link at its rank among its receiver's arrivals (filed in merge_order after the
// receiver's kept links): by sender, and by index in the added arrays between equal senders
// (a receiver links a sender at most once, so that only keeps the places apart).
__kernel void order_arrivals(PARAMS_OF(ORDER_ARRIVALS_ARGS)) {
  int j = get_global_id(0);
  if (j >= added_count) return;
  int r = added_receivers[j];
  int s = added_senders[j];
  int first_arrival = next_begin[r] + (int)kept_of(r, link_begin, link_count_of, kept_scan,
                                                   kept_totals);
  int end = next_begin[r] + next_count[r];
  int rank = 0;
  for (int place = first_arrival; place < end; ++place) {
    int other = merge_order[place];
    int other_sender = added_senders[other];
    rank += other_sender < s || (other_sender == s && other < j);
  }
  int slot = first_arrival + rank;
  next_receivers[slot] = r;
  next_senders[slot] = s;
  next_form_factors[slot] = added_form_factors[j];
  next_visibilities[slot] = added_visibilities[j];
}
