// One refine round of hierarchical radiosity on flattened hierarchy buffers
// (host/solve/opencl/hierarchical_opencl.cpp runs them; DESIGN.md section 4).
//
// Nodes are structure-of-arrays buffers indexed by node id, a node's four children contiguous.
// Links are arrays grouped by receiver: node n's are [link_begin[n], +link_count[n]).
// A round starts decided: the oracle has flagged the leaves to split and given each refined
// link a candidate slot (an integer atomic: the slots' order is free, since prefix sums decide
// later where the replacements land), and the host has read the round's counts. A prefix sum
// of the flags gives child slots; split_nodes writes the children; the four links that replace
// each refined one get their pairs, form factors and rays in hierarchy_links.cl;
// scan_placements (scanned by blocks only, its consumers adding the blocks between) and
// scan_segment_sizes, prefix sums whose first pass computes what they sum, give every
// surviving link its slot in the next arrays, again grouped by receiver;
// scatter_links writes them and runs the oracle on the new ones, which decides the next round.
// decide_links runs it on every link, for the first round of an iteration. The same decisions
// as the CPU (solve/cpu/hierarchical.cpp), from the same formulas (solve/hierarchical_link.h,
// mesh/hierarchy_geometry.h).

// The round's counts, one buffer the kernels keep current so that the host reads it as it is:
// [2] the links there are (scatter_links, place_root_segments), [3] the change of B of the last
// iteration (a float's bits, summed by the last pull_level of hierarchy_solve.cl), the node count of each level from ROUND_LEVELS_AT
// (split_nodes adds the children), and two pairs of counters, at 0 and at ROUND_LEVELS_AT +
// LEVEL_COUNT: links refined and leaves to split, which the oracle counts. Rounds take the
// pairs in turn, since scatter_links counts the next round's while it resets its own.
#define ROUND_LINKS 2
#ifndef ROUND_LEVELS_AT
#define ROUND_LEVELS_AT 4
#endif
#ifndef LEVEL_COUNT
#define LEVEL_COUNT 16
#endif
#define COUNTER_REFINED 0
#define COUNTER_SPLITS 1

// Node arrays a round reads and split_nodes extends.
#define NODE_ARGS                                                                                 \
  __global float4 *node_corners, __global int *node_corner_counts, __global float4 *node_normals, \
      __global float4 *node_centroids, __global float *node_areas, __global int *node_surfaces,   \
      __global float4 *reflectance, __global float4 *emission, __global float4 *radiosity,        \
      __global float4 *gathered, __global int *parents, __global int *first_child,                \
      __global int *levels

inline float channel_sum(float4 v) { return v.x + v.y + v.z; }

// hr_may_split, or the node has children already.
inline int node_splittable(int node, __global const int *first_child, __global const int *levels,
                           __global const float *areas, int max_depth, float min_area) {
  return first_child[node] >= 0 || hr_may_split(levels[node], areas[node], max_depth, min_area);
}

// What the oracle reads of the nodes, its thresholds, and where it leaves the leaves to split
// and the counters of the round it decides (`counters`: the first of the pair in round_counts).
#define ORACLE_ARGS                                                                                \
  __global const float4 *radiosity, __global const float4 *emission, __global const float *areas, \
      __global const int *levels, __global const int *first_child, float eps, float shadow_eps,    \
      float min_area, int max_depth, __global uint *split_wanted, __global uint *round_counts,     \
      int counters
#define ORACLE_VALUES                                                                           \
  radiosity, emission, areas, levels, first_child, eps, shadow_eps, min_area, max_depth,        \
      split_wanted, round_counts, counters

// The oracle on link `k` (r <- s with F and V), its decision in decisions[k]: a leaf to split
// gets split_wanted 1, the first link to flag it counting it; a refined link takes a slot from
// the count of refined links, and refined_links names it by its slot.
inline void decide(int k, int r, int s, float form_factor, float visibility, ORACLE_ARGS,
                   __global uchar *decisions, __global uint *refined_slots,
                   __global int *refined_links) {
  int decision =
      hr_refine(channel_sum(radiosity[s]), channel_sum(emission[s]) > 0.0f, form_factor,
                visibility, areas[r], areas[s],
                node_splittable(r, first_child, levels, areas, max_depth, min_area),
                node_splittable(s, first_child, levels, areas, max_depth, min_area), eps,
                shadow_eps);
  int leaf = -1;
  if (decision == HR_SPLIT_RECEIVER && first_child[r] < 0) leaf = r;
  if (decision == HR_SPLIT_SENDER && first_child[s] < 0) leaf = s;
  if (leaf >= 0 && atomic_xchg(&split_wanted[leaf], 1u) == 0u) {
    atomic_inc(&round_counts[counters + COUNTER_SPLITS]);
  }
  decisions[k] = (uchar)decision;
  if (decision != HR_KEEP) {
    uint slot = atomic_inc(&round_counts[counters + COUNTER_REFINED]);
    refined_slots[k] = slot;
    refined_links[slot] = k;
  }
}

// The oracle on every link: the first round of an iteration (later rounds are decided by
// scatter_links). The host may know only a bound on the links; the count is
// link_begin[node_count], the total of the prefix sum that placed them; the links past it are
// kept.
__kernel void decide_links(int link_bound, int node_count, __global const int *link_begin,
                           __global const int *receivers, __global const int *senders,
                           __global const float *form_factors, __global const float *visibilities,
                           ORACLE_ARGS, __global uchar *decisions, __global uint *refined_slots,
                           __global int *refined_links) {
  int k = get_global_id(0);
  if (k >= link_bound) return;
  if (k < link_begin[node_count]) {
    decide(k, receivers[k], senders[k], form_factors[k], visibilities[k], ORACLE_VALUES,
           decisions, refined_slots, refined_links);
  } else {
    decisions[k] = (uchar)HR_KEEP;
  }
}

// The four children of each leaf with split_wanted, at node_count + 4 * its split slot (the
// exclusive prefix sum of split_wanted), so they are numbered in parent order as on the CPU:
// HR_CHILD_COUNT work-items per node, one per child. split_slots holds the prefix sum, or with
// `partial_scan` only its first pass (each block scanned on its own, block_totals after), and
// each group adds the totals of the blocks before its own. Each child starts with its parent's
// radiosity and no links; the flags are left cleared for the next round, and the level sizes
// of round_counts count the children.
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void split_nodes(
    int node_count, int counters, __global uint *split_wanted, __global const uint *split_slots,
    int partial_scan, __global const uint *block_totals, NODE_ARGS, __global int *link_begin,
    __global int *link_count, __global uint *round_counts) {
  __local uint partial[SCAN_GROUP_SIZE];
  // Launched before the host knows whether the round splits anything (behind its read).
  if (round_counts[counters + COUNTER_SPLITS] == 0u) return;
  int n = get_global_id(0) / HR_CHILD_COUNT;
  int c = get_global_id(0) % HR_CHILD_COUNT;
  // A group's nodes lie in one block of the scan (SCAN_BLOCK is a multiple of its nodes).
  uint block = (uint)(get_group_id(0) * (SCAN_GROUP_SIZE / HR_CHILD_COUNT)) / SCAN_BLOCK;
  uint offset = partial_scan ? blocks_before(block, block_totals, partial) : 0u;
  uint wanted = n < node_count ? split_wanted[n] : 0u;
  // Every child's work-item has read the flag before the first clears it.
  barrier(CLK_GLOBAL_MEM_FENCE);
  if (!wanted) return;
  int first = node_count + HR_CHILD_COUNT * (int)(split_slots[n] + offset);
  if (c == 0) {
    split_wanted[n] = 0;
    first_child[n] = first;
    atomic_add(&round_counts[ROUND_LEVELS_AT + levels[n] + 1], (uint)HR_CHILD_COUNT);
  }
  int count = node_corner_counts[n];
  float3 corners[4];
  for (int k = 0; k < 4; ++k) corners[k] = node_corners[4 * n + k].xyz;
  int child = first + c;
  float3 child_corners[4];
  hr_child_corners(corners, count, c, child_corners);
  for (int k = 0; k < 4; ++k) {
    node_corners[4 * child + k] = (float4)(child_corners[min(k, count - 1)], 0.0f);
  }
  node_corner_counts[child] = count;
  node_normals[child] = node_normals[n];
  node_centroids[child] = (float4)(hr_centroid(child_corners, count), 0.0f);
  node_areas[child] = hr_area(child_corners, count);
  node_surfaces[child] = node_surfaces[n];
  reflectance[child] = reflectance[n];
  emission[child] = emission[n];
  radiosity[child] = radiosity[n];
  gathered[child] = (float4)(0.0f);
  parents[child] = n;
  first_child[child] = -1;
  levels[child] = levels[n] + 1;
  link_begin[child] = 0;
  link_count[child] = 0;
  split_wanted[child] = 0;
}

inline bool candidate_kept(int candidate, __global const float *form_factors,
                           __global const float *visibilities) {
  return form_factors[candidate] > 0.0f && visibilities[candidate] > 0.0f;
}

// A link's placement counts, one prefix sum for all: s0 how many links it leaves in its
// receiver's next segment (itself when kept, its surviving candidates when its sender split),
// s1 to s4 which of its four candidates survive when its receiver is split (one per child).
// Scanned packed in a uint2 (s0 in 12 bits, s1 and s2 in 10 bits each of x; s3 and s4 in 10
// bits each of y): the sums within one block of SCAN_BLOCK links, at most 4 per link in s0 and
// 1 in the others, fit their fields, so packed additions add each field. Sums across blocks
// are taken unpacked (placements_between).
#if 4 * SCAN_BLOCK >= (1 << 12) || SCAN_BLOCK >= (1 << 10)
#error "a block's placement sums overflow their packed fields"
#endif

inline uint2 pack_placement(uint own, uint c0, uint c1, uint c2, uint c3) {
  return (uint2)(own | (c0 << 12) | (c1 << 22), c2 | (c3 << 10));
}

inline uint8 unpack_placement(uint2 p) {
  return (uint8)(p.x & 0xfffu, (p.x >> 12) & 0x3ffu, p.x >> 22, p.y & 0x3ffu, p.y >> 10, 0u, 0u,
                 0u);
}

inline uint own_part(uint8 v) { return v.s0; }

inline uint child_part(uint8 v, int c) {
  return c == 0 ? v.s1 : (c == 1 ? v.s2 : (c == 2 ? v.s3 : v.s4));
}

inline uint2 link_placement(int k, __global const uchar *decisions,
                            __global const uint *refined_slots,
                            __global const float *candidate_form_factors,
                            __global const float *candidate_visibilities) {
  int decision = decisions[k];
  uint survives[HR_CHILD_COUNT] = {0, 0, 0, 0};
  if (decision != HR_KEEP) {
    int slot = HR_CHILD_COUNT * (int)refined_slots[k];
    for (int c = 0; c < HR_CHILD_COUNT; ++c) {
      survives[c] = candidate_kept(slot + c, candidate_form_factors, candidate_visibilities);
    }
  }
  uint own = decision == HR_KEEP ? 1u : 0u;
  if (decision == HR_SPLIT_SENDER) own = survives[0] + survives[1] + survives[2] + survives[3];
  bool pushed = decision == HR_SPLIT_RECEIVER;
  return pack_placement(own, pushed ? survives[0] : 0u, pushed ? survives[1] : 0u,
                        pushed ? survives[2] : 0u, pushed ? survives[3] : 0u);
}

// The placements of links [0, link_count), scanned block by block in the same launch and left
// so: placement_slots holds each block's own exclusive prefix sum (position link_count too,
// where the last block's ends) and placement_totals each block's total. Its consumers need
// only the placements between two links of one segment (placements_between), which adds the
// totals of the blocks the two lie apart: no second pass over the links.
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void scan_placements(
    uint link_count, __global const uchar *decisions, __global const uint *refined_slots,
    __global const float *candidate_form_factors, __global const float *candidate_visibilities,
    __global uint2 *placement_slots, __global uint2 *placement_totals) {
  __local uint2 block[SCAN_BLOCK];
  uint local_id = get_local_id(0);
  uint group = get_group_id(0);
  uint first = group * SCAN_BLOCK + local_id;
  uint second = first + SCAN_GROUP_SIZE;
  block[local_id] = first < link_count
                        ? link_placement(first, decisions, refined_slots, candidate_form_factors,
                                         candidate_visibilities)
                        : (uint2)(0);
  block[local_id + SCAN_GROUP_SIZE] =
      second < link_count ? link_placement(second, decisions, refined_slots, candidate_form_factors,
                                           candidate_visibilities)
                          : (uint2)(0);
  uint2 total = block_scan_uint2(block);
  if (local_id == 0) {
    placement_totals[group] = total;
    // link_count in this block (at its end: the block after, which starts from 0).
    uint end = link_count - group * SCAN_BLOCK;
    if (end <= SCAN_BLOCK) {
      placement_slots[link_count] = end < SCAN_BLOCK ? block[end] : (uint2)(0);
    }
  }
  if (first < link_count) placement_slots[first] = block[local_id];
  if (second < link_count) placement_slots[second] = block[local_id + SCAN_GROUP_SIZE];
}

// The placements of links [from, to) (from <= to), from scan_placements' blocks.
inline uint8 placements_between(uint from, uint to, __global const uint2 *placement_slots,
                                __global const uint2 *placement_totals) {
  // Unsigned: the difference may wrap while blocks lie between, and the totals unwrap it.
  uint8 between =
      unpack_placement(placement_slots[to]) - unpack_placement(placement_slots[from]);
  for (uint b = from / SCAN_BLOCK; b < to / SCAN_BLOCK; ++b) {
    between += unpack_placement(placement_totals[b]);
  }
  return between;
}

// How many of the next links node n keeps or gains in its own segment (its old segment
// [begin, begin + count)).
inline uint own_size(int begin, int count, __global const uint2 *placement_slots,
                     __global const uint2 *placement_totals) {
  return own_part(
      placements_between(begin, begin + count, placement_slots, placement_totals));
}

// Every node's next segment: its own links (kept, or to a split sender's children), then those
// its parent's split-receiver links push down to it (its child part over the parent's
// segment).
inline uint segment_size(int n, __global const int *parents, __global const int *first_child,
                         __global const uint2 *placement_slots,
                         __global const uint2 *placement_totals, __global const int *link_begin,
                         __global const int *link_count_of) {
  uint size = own_size(link_begin[n], link_count_of[n], placement_slots, placement_totals);
  int p = parents[n];
  if (p >= 0) {
    int begin = link_begin[p];
    uint8 parents_links =
        placements_between(begin, begin + link_count_of[p], placement_slots, placement_totals);
    size += child_part(parents_links, n - first_child[p]);
  }
  return size;
}

// The next segment sizes of nodes [0, node_count) into next_count, and each block of them
// scanned in the same launch into segment_scan, with the blocks' totals: the first pass of the
// prefix sum that gives the next segment starts, which scatter_links completes (or, with very
// many blocks, DeviceScan::finish before it).
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void scan_segment_sizes(
    uint node_count, __global const int *parents, __global const int *first_child,
    __global const uint2 *placement_slots, __global const uint2 *placement_totals,
    __global const int *link_begin, __global const int *link_count_of, __global int *next_count,
    __global uint *segment_scan, __global uint *block_totals) {
  __local uint block[SCAN_BLOCK];
  uint local_id = get_local_id(0);
  uint first = get_group_id(0) * SCAN_BLOCK + local_id;
  uint second = first + SCAN_GROUP_SIZE;
  for (int part = 0; part < 2; ++part) {
    uint n = part ? second : first;
    uint size = 0;
    if (n < node_count) {
      size = segment_size(n, parents, first_child, placement_slots, placement_totals, link_begin,
                          link_count_of);
      next_count[n] = (int)size;
    }
    block[local_id + part * SCAN_GROUP_SIZE] = size;
  }
  uint total = block_scan_uint(block);
  if (local_id == 0) block_totals[get_group_id(0)] = total;
  if (first < node_count) segment_scan[first] = block[local_id];
  if (second < node_count) segment_scan[second] = block[local_id + SCAN_GROUP_SIZE];
}

// Blocks of scan_segment_sizes whose totals scatter_links scans itself (in local memory).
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

// Writes the next link arrays, grouped by receiver in node order: a receiver's kept links and
// its links to split senders' children in old order, then the links pushed down from its
// parent in the parent's order; and decides the next round, the oracle on the new links (the
// others are decided and kept) with `counters` for its counts. The next segment starts are
// segment_scan completed: with segment_blocks > 0 each group adds the scanned totals of the
// blocks before (scan_totals), with 0 it is complete already; the first next_node_count + 1
// work-items write them to next_begin (the next link count last). The first work-item leaves
// the next link count in round_counts and resets this round's counters (`own_counters`).
// Launched over max(link_count, next_node_count + 1) work-items.
__kernel __attribute__((reqd_work_group_size(SCAN_GROUP_SIZE, 1, 1))) void scatter_links(
    int link_count, __global const int *link_receivers, __global const int *link_senders,
    __global const float *link_form_factors, __global const float *link_visibilities,
    __global const uchar *link_decisions, __global const uint *link_refined_slots,
    __global const int *candidate_receivers, __global const int *candidate_senders,
    __global const float *candidate_form_factors, __global const float *candidate_visibilities,
    __global const uint2 *placement_slots, __global const uint2 *placement_totals,
    __global const int *link_begin, __global const int *link_count_of,
    __global const uint *segment_scan, __global const uint *segment_totals, int segment_blocks,
    __global int *next_begin, __global int *next_receivers, __global int *next_senders,
    __global float *next_form_factors, __global float *next_visibilities, int next_node_count,
    int own_counters, ORACLE_ARGS, __global uchar *next_decisions,
    __global uint *next_refined_slots, __global int *refined_links) {
  __local uint runs[SCAN_BLOCK];
  __local uint offsets[SCATTER_SCANNED_BLOCKS + 1];
  // Every group passes the scan's barriers, scanning nothing when segment_scan is complete.
  scan_totals((uint)segment_blocks, segment_totals, runs, offsets);
  uint next_links = segment_blocks > 0 ? offsets[segment_blocks] : segment_scan[next_node_count];
  int k = get_global_id(0);
  if (k < next_node_count) {
    next_begin[k] = (int)segment_start(k, segment_scan, segment_blocks, offsets);
  }
  if (k == next_node_count) next_begin[k] = (int)next_links;
  if (k == 0) {
    round_counts[own_counters + COUNTER_REFINED] = 0;
    round_counts[own_counters + COUNTER_SPLITS] = 0;
    round_counts[ROUND_LINKS] = next_links;
  }
  if (k >= link_count) return;
  int decision = link_decisions[k];
  int r = link_receivers[k];
  int begin = link_begin[r];
  // The placements of the links before k in its segment.
  uint8 before = placements_between(begin, k, placement_slots, placement_totals);
  uint slot = segment_start(r, segment_scan, segment_blocks, offsets) + own_part(before);
  if (decision == HR_KEEP) {
    next_receivers[slot] = r;
    next_senders[slot] = link_senders[k];
    next_form_factors[slot] = link_form_factors[k];
    next_visibilities[slot] = link_visibilities[k];
    next_decisions[slot] = (uchar)HR_KEEP;
    return;
  }
  int first_candidate = HR_CHILD_COUNT * (int)link_refined_slots[k];
  for (int c = 0; c < HR_CHILD_COUNT; ++c) {
    int candidate = first_candidate + c;
    if (!candidate_kept(candidate, candidate_form_factors, candidate_visibilities)) continue;
    uint target;
    if (decision == HR_SPLIT_SENDER) {
      target = slot++;
    } else {
      int child = first_child[r] + c;
      target = segment_start(child, segment_scan, segment_blocks, offsets) +
               own_size(link_begin[child], link_count_of[child], placement_slots,
                        placement_totals) +
               child_part(before, c);
    }
    int receiver = candidate_receivers[candidate];
    int sender = candidate_senders[candidate];
    float form_factor = candidate_form_factors[candidate];
    float visibility = candidate_visibilities[candidate];
    next_receivers[target] = receiver;
    next_senders[target] = sender;
    next_form_factors[target] = form_factor;
    next_visibilities[target] = visibility;
    decide((int)target, receiver, sender, form_factor, visibility, ORACLE_VALUES, next_decisions,
           next_refined_slots, refined_links);
  }
}

// Initial linking: candidate i = r * root_count + s for every ordered pair of roots (r == s
// gets no form factor and does not survive).
__kernel void make_root_pairs(int root_count, __global int *candidate_receivers,
                              __global int *candidate_senders) {
  int i = get_global_id(0);
  if (i >= root_count * root_count) return;
  candidate_receivers[i] = i / root_count;
  candidate_senders[i] = i % root_count;
}

__kernel void flag_surviving(int count, __global const float *candidate_form_factors,
                             __global const float *candidate_visibilities, __global uint *flags) {
  int i = get_global_id(0);
  if (i < count) flags[i] = candidate_kept(i, candidate_form_factors, candidate_visibilities);
}

// The surviving root pairs, compacted in pair order (so grouped by receiver).
__kernel void compact_root_links(int count, __global const int *candidate_receivers,
                                 __global const int *candidate_senders,
                                 __global const float *candidate_form_factors,
                                 __global const float *candidate_visibilities,
                                 __global const uint *slots, __global int *next_receivers,
                                 __global int *next_senders, __global float *next_form_factors,
                                 __global float *next_visibilities) {
  int i = get_global_id(0);
  if (i >= count || !candidate_kept(i, candidate_form_factors, candidate_visibilities)) return;
  uint slot = slots[i];
  next_receivers[slot] = candidate_receivers[i];
  next_senders[slot] = candidate_senders[i];
  next_form_factors[slot] = candidate_form_factors[i];
  next_visibilities[slot] = candidate_visibilities[i];
}

// The roots' segments, and the link count after them (as the prefix sums of a round leave it,
// and in round_counts).
__kernel void place_root_segments(int root_count, __global const uint *slots,
                                  __global int *link_begin, __global int *link_count,
                                  __global uint *round_counts) {
  int r = get_global_id(0);
  if (r > root_count) return;
  link_begin[r] = (int)slots[r * root_count];
  if (r == root_count) round_counts[ROUND_LINKS] = slots[root_count * root_count];
  if (r < root_count) link_count[r] = (int)(slots[(r + 1) * root_count] - slots[r * root_count]);
}
