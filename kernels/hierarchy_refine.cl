// The refine rounds of hierarchical radiosity on flattened hierarchy buffers
// (host/solve/opencl/device_refine.cpp and device_root_links.cpp run them; docs/DESIGN.md
// section 4): the oracle over every link for an iteration's first round, the splits of the
// leaves a round flags, and the initial linking of the roots. The oracle and the round's counts
// are hierarchy_oracle.cl's.
//
// Nodes are structure-of-arrays buffers indexed by node id, a node's four children contiguous.
// Links are arrays grouped by receiver: node n's are [link_begin[n], +link_count_of[n]).
// A round starts decided: the oracle has flagged the leaves to split and given each refined
// link a candidate slot, and the host has read the round's counts. split_nodes writes the
// children, at slots from the flags the oracle counted per block; the four links that replace
// each refined one are evaluated and decided in hierarchy_links.cl, and the links an iteration adds are
// merged into the arrays grouped by receiver once its rounds end (hierarchy_merge.cl).

#include "shared/hierarchy_kernel_args.h"
#include "shared/hierarchy_geometry.h"
#include "shared/hierarchical_link.h"
#include "block_scan.cl"
#include "hierarchy_oracle.cl"

// The oracle on links [0, link_count): the first round of an iteration (the later rounds are
// decided by replace_links, hierarchy_links.cl, on the replacements they make), two links
// per work-item in blocks of SCAN_BLOCK. The links' decisions are final for the iteration, so
// each block also scans its kept flags for the merge (hierarchy_merge.cl) and leaves them so:
// kept_scan holds each block's own exclusive prefix sum (at link_count too, where the last
// block's ends) and kept_totals each block's total.
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void decide_links(
    PARAMS_OF(DECIDE_LINKS_ARGS)) {
  __local uint block[SCAN_BLOCK];
  int local_id = get_local_id(0);
  int group = get_group_id(0);
  int first = group * SCAN_BLOCK + local_id;
  for (int k = first; k < first + SCAN_BLOCK; k += SCAN_GROUP_SIZE) {
    bool kept = k < link_count &&
                decide(k, receivers[k], senders[k], form_factors[k], visibilities[k], areas,
                       NAMES_OF(ORACLE_ARGS), decisions, refined_links) == HR_KEEP;
    block[k - group * SCAN_BLOCK] = kept;
  }
  uint total = block_scan_uint(block);
  if (local_id == 0) {
    kept_totals[group] = total;
    // link_count in this block (at its end: the block after, which starts from 0).
    int end = link_count - group * SCAN_BLOCK;
    if (end >= 0 && end <= SCAN_BLOCK) kept_scan[link_count] = end < SCAN_BLOCK ? block[end] : 0u;
  }
  for (int k = first; k < first + SCAN_BLOCK && k < link_count; k += SCAN_GROUP_SIZE) {
    kept_scan[k] = block[k - group * SCAN_BLOCK];
  }
}

// The round's counts [0, count) copied for the host's read, which goes on a queue of its own
// (ClRuntime::read_queue): the kernels behind the read may change them meanwhile.
__kernel void copy_round_counts(PARAMS_OF(COPY_ROUND_COUNTS_ARGS)) {
  int i = get_global_id(0);
  if (i < count) counts_read[i] = round_counts[i];
}

// The four children of each leaf with split_wanted, at node_count + 4 * its split slot (the
// number of flagged leaves before it), so they are numbered in parent order as on the CPU:
// HR_CHILD_COUNT work-items per node, one per child, each group the SPLIT_BLOCK nodes of one
// block of split_counts (the flags the oracle counted per block). A group adds the counts of
// the blocks before its own (or, with `offsets_given`, reads their exclusive prefix sum from
// split_offsets, for many blocks) and the flags before each node within its block. Each child
// starts with its parent's radiosity, its own scene form factor, no links and no arrivals for
// the merge
// (hierarchy_merge.cl); the flags are left cleared for the next round (replace_links clears
// the counts once the round goes ahead), and the level sizes of round_counts count the
// children.
// The scene form factor of a node (hr_link_normalization): the analytic F from its
// receiver_samples^2 samples to every root polygon, unoccluded, in root order (as the CPU's
// set_scene_form_factors sums).
inline float scene_form_factor(const float3 *corners, int count, float3 normal, float3 centroid,
                               int root_count, int receiver_samples,
                               __global const float4 *node_corners,
                               __global const int *node_corner_counts,
                               __global const float4 *node_normals,
                               __global const float4 *node_centroids,
                               __global const float *node_areas) {
  float total = 0.0f;
  for (int root = 0; root < root_count; ++root) {
    float3 root_corners[4];
    for (int k = 0; k < 4; ++k) root_corners[k] = node_corners[4 * root + k].xyz;
    total += ff_element_to_element(corners, count, normal, centroid, root_corners,
                                   node_corner_counts[root], node_normals[root].xyz,
                                   node_centroids[root].xyz, node_areas[root], FF_KIND_ANALYTIC,
                                   receiver_samples);
  }
  return total;
}

__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void split_nodes(
    PARAMS_OF(SPLIT_NODES_ARGS)) {
  __local uint partial[SCAN_GROUP_SIZE];
  __local uint flags[SPLIT_BLOCK];
  // Launched before the host knows what the round splits (behind its read): nothing when it
  // splits nothing or its children would not fit the node arrays' room (the host then grows
  // them and splits again).
  if (!splits_fit(round_counts, counters, node_count, node_room)) return;
  int n = get_global_id(0) / HR_CHILD_COUNT;
  int c = get_global_id(0) % HR_CHILD_COUNT;
  int in_block = get_local_id(0) / HR_CHILD_COUNT;
  uint block = get_group_id(0);
  // Every work-item passes the sum's barriers, summing nothing when the offsets are given.
  uint before = blocks_before(offsets_given ? 0u : block, split_counts, partial);
  if (offsets_given) before = split_offsets[block];
  if (c == 0) flags[in_block] = n < node_count ? split_wanted[n] : 0u;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (!flags[in_block]) return;
  uint slot = before;
  for (int k = 0; k < in_block; ++k) slot += flags[k];
  int first = node_count + HR_CHILD_COUNT * (int)slot;
  if (c == 0) {
    split_wanted[n] = 0;
    first_child[n] = first;
    atomic_add(&round_counts[ROUND_LEVELS_AT + levels[n] + 1], (uint)HR_CHILD_COUNT);
  }
  int count = corner_counts[n];
  float3 parent_corners[4];
  for (int k = 0; k < 4; ++k) parent_corners[k] = corners[4 * n + k].xyz;
  int child = first + c;
  float3 child_corners[4];
  hr_child_corners(parent_corners, count, c, child_corners);
  for (int k = 0; k < 4; ++k) {
    corners[4 * child + k] = (float4)(child_corners[min(k, count - 1)], 0.0f);
  }
  corner_counts[child] = count;
  normals[child] = normals[n];
  float3 child_centroid = hr_centroid(child_corners, count);
  centroids[child] = (float4)(child_centroid, 0.0f);
  scene_form_factors[child] = scene_form_factor(
      child_corners, count, normals[n].xyz, child_centroid, root_count, receiver_samples,
      corners, corner_counts, normals, centroids, areas);
  areas[child] = hr_area(child_corners, count);
  surfaces[child] = surfaces[n];
  reflectance[child] = reflectance[n];
  emission[child] = emission[n];
  radiosity[child] = radiosity[n];
  // Until the next push/pull the children send as their parent did (the row scale in the
  // gains' w with them).
  ambient_gains[child] = ambient_gains[n];
  sent[child] = sent[n];
  sent_gains[child] = sent_gains[n];
  column_sums[child] = 0u;
  gathered[child] = (float4)(0.0f);
  parents[child] = n;
  first_child[child] = -1;
  levels[child] = levels[n] + 1;
  link_begin[child] = 0;
  link_count_of[child] = 0;
  arrivals[child] = 0;
  split_wanted[child] = 0;
}

// Initial linking, one slice of receiver roots [first_receiver, first_receiver +
// receiver_count) at a time: candidate i = (r - first_receiver) * root_count + s for receiver r
// and every root s (r == s gets no form factor and does not survive).
__kernel void make_root_pairs(PARAMS_OF(MAKE_ROOT_PAIRS_ARGS)) {
  int i = get_global_id(0);
  if (i >= receiver_count * root_count) return;
  candidate_receivers[i] = first_receiver + i / root_count;
  candidate_senders[i] = i % root_count;
}

__kernel void flag_surviving(PARAMS_OF(FLAG_SURVIVING_ARGS)) {
  int i = get_global_id(0);
  if (i < count) flags[i] = candidate_kept(i, candidate_form_factors);
}

// The surviving pairs of a slice, compacted in pair order (so grouped by receiver) after the
// link_base links of the slices before.
__kernel void compact_root_links(PARAMS_OF(COMPACT_ROOT_LINKS_ARGS)) {
  int i = get_global_id(0);
  if (i >= count || !candidate_kept(i, candidate_form_factors)) return;
  uint slot = link_base + slots[i];
  link_receivers[slot] = candidate_receivers[i];
  link_senders[slot] = candidate_senders[i];
  link_form_factors[slot] = candidate_form_factors[i];
  link_visibilities[slot] = candidate_visibilities[i];
}

// The segments of a slice's receivers from its surviving pairs' prefix sum, after the
// link_base links of the slices before: receiver_count + 1 starts (the last is where the next
// slice begins, the link count after the last slice).
__kernel void place_root_segments(PARAMS_OF(PLACE_ROOT_SEGMENTS_ARGS)) {
  int r = get_global_id(0);
  if (r > receiver_count) return;
  link_begin[first_receiver + r] = link_base + (int)slots[r * root_count];
  if (r < receiver_count) {
    link_count_of[first_receiver + r] = (int)(slots[(r + 1) * root_count] - slots[r * root_count]);
  }
}

// Undoes the splits a round made behind the read that ended the solve: their parents, the
// nodes whose first child lies past node_count, are leaves again.
__kernel void undo_splits(PARAMS_OF(UNDO_SPLITS_ARGS)) {
  int n = get_global_id(0);
  if (n < node_count && first_child[n] >= node_count) first_child[n] = -1;
}
