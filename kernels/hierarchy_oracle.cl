// The refinement oracle of hierarchical radiosity on the device, and the counts a refine round
// keeps for the host: shared by the programs of hierarchy_refine.cl (the first round of an
// iteration, over every link) and hierarchy_links.cl (the later rounds, over the replacements
// a round makes). The decisions are the CPU's (solve/cpu/hierarchical.cpp), from the same
// formulas (shared/hierarchical_link.h).

#include "shared/hierarchy_kernel_args.h"
#include "shared/hierarchy_geometry.h"
#include "shared/hierarchical_link.h"
#include "block_scan.cl"

// The round's counts, one buffer the kernels keep current so that the host reads it as it is:
// [ROUND_ADDED_AT] the links the iteration's rounds have added (replace_links counts them, the
// merge of hierarchy_merge.cl takes them in), [3] the change of B of the last iteration (a
// float's bits, summed by pull_top_levels of hierarchy_solve.cl), the node count of each
// level from ROUND_LEVELS_AT (split_nodes adds the children), and three pairs of counters, at 0
// and at ROUND_LEVELS_AT + LEVEL_COUNT and 2 after: links refined and leaves to split, which the
// oracle counts. Rounds take the pairs in turn: a round's replacements are counted from one pair
// while its oracle counts the next round's on the second and it clears the third.
#ifndef ROUND_ADDED_AT
#define ROUND_ADDED_AT 2
#endif
#ifndef ROUND_LEVELS_AT
#define ROUND_LEVELS_AT 4
#endif
#ifndef LEVEL_COUNT
#define LEVEL_COUNT 16
#endif
#define COUNTER_REFINED 0
#define COUNTER_SPLITS 1

// The nodes of one block of split_counts: those of one work-group of split_nodes (four
// work-items per node). The oracle counts the leaves it flags per block, so that split_nodes
// numbers the children without a prefix sum over the flags first.
#define SPLIT_BLOCK (SCAN_GROUP_SIZE / HR_CHILD_COUNT)

inline float channel_sum(float4 v) { return v.x + v.y + v.z; }

// Whether the round counted on the pair at `counters` makes children (leaves to split) and
// they fit the node arrays' room beside the node_count nodes before them.
inline bool splits_fit(__global const uint *round_counts, int counters, int node_count,
                       int node_room) {
  ulong splits = round_counts[counters + COUNTER_SPLITS];
  return splits > 0 && (ulong)node_count + HR_CHILD_COUNT * splits <= (ulong)node_room;
}

// hr_may_split, or the node has children already.
inline int node_splittable(int node, __global const int *first_child, __global const int *levels,
                           __global const float *areas, int max_depth, float min_area) {
  return first_child[node] >= 0 || hr_may_split(levels[node], areas[node], max_depth, min_area);
}

// Whether a candidate link survives its evaluation: light passes (F > 0). A fully occluded one
// (V = 0) is kept for its F, which counts in hr_link_normalization (hr_refine refines it above
// eps as a visible one).
inline bool candidate_kept(int candidate, __global const float *form_factors) {
  return form_factors[candidate] > 0.0f;
}

// ORACLE_ARGS (shared/hierarchy_kernel_args.h): what the oracle reads besides the node areas, its
// thresholds, and where it counts the round it decides.

// The oracle on link `k` (r <- s with F and V), its decision (returned) in decisions[k]: a leaf to split
// gets split_wanted 1, the first link to flag it counting it (in the round's counters and its
// block's split_counts); a refined link takes a slot from
// the count of refined links, and refined_links names it by its slot. The slots' order is free:
// the replacements of a refined link are evaluated on their own, and the merge orders the links
// it places (hierarchy_merge.cl), so the result is the same bits every run.
inline int decide(int k, int r, int s, float form_factor, float visibility,
                  __global const float *areas, PARAMS_OF(ORACLE_ARGS),
                  __global uchar *decisions, __global int *refined_links) {
  float power = hr_threshold_power(*radiated_power);
  int decision =
      hr_refine(channel_sum(radiosity[s]), channel_sum(emission[s]) > 0.0f, form_factor,
                visibility, areas[r], areas[s],
                node_splittable(r, first_child, levels, areas, max_depth, min_area),
                node_splittable(s, first_child, levels, areas, max_depth, min_area),
                eps * power, shadow_eps * power);
  int leaf = -1;
  if (decision == HR_SPLIT_RECEIVER && first_child[r] < 0) leaf = r;
  if (decision == HR_SPLIT_SENDER && first_child[s] < 0) leaf = s;
  if (leaf >= 0 && atomic_xchg(&split_wanted[leaf], 1u) == 0u) {
    atomic_inc(&round_counts[counters + COUNTER_SPLITS]);
    atomic_inc(&split_counts[leaf / SPLIT_BLOCK]);
  }
  decisions[k] = (uchar)decision;
  if (decision != HR_KEEP) {
    uint slot = atomic_inc(&round_counts[counters + COUNTER_REFINED]);
    refined_links[slot] = k;
  }
  return decision;
}
