// Gather and push/pull of hierarchical radiosity on the flattened hierarchy buffers (the CPU's
// gather and push_pull in solve/cpu/hierarchical.cpp).

#include "shared/hierarchy_kernel_args.h"
#include "shared/hierarchy_geometry.h"
#include "shared/hierarchical_link.h"
#include "shared/ambient_correction.h"
#include "block_scan.cl"

#ifndef GATHER_GROUP_SIZE
#define GATHER_GROUP_SIZE 256
#endif
#ifndef GATHER_LANES
#define GATHER_LANES 8
#endif

// Bg of every node: rho times the sum of F V t B_s over its segment of the links (what the
// senders send, sent), and the sums of the links' F t without and with V (linked_form_factors),
// GATHER_LANES work-items per node: lane
// j sums links j, j + GATHER_LANES, ... in order, then the lanes' sums are added in a fixed
// tree. The same bits on every run, and a node with many links (a root linked to every other)
// does not hold up the launch.
__kernel __attribute__((reqd_work_group_size(GATHER_GROUP_SIZE, 1, 1))) void gather_links(
    PARAMS_OF(GATHER_LINKS_ARGS)) {
  __local float4 partial[GATHER_GROUP_SIZE];
  __local float2 partial_linked[GATHER_GROUP_SIZE];
  int local_id = get_local_id(0);
  int lane = local_id % GATHER_LANES;
  int n = get_global_id(0) / GATHER_LANES;
  float4 sum = (float4)(0.0f);
  float2 linked = (float2)(0.0f);
  if (n < node_count) {
    int end = link_begin[n] + link_count_of[n];
    for (int k = link_begin[n] + lane; k < end; k += GATHER_LANES) {
      // The sender sends t B (its column scale t in .w): the rows add up F t.
      float4 from = sent[senders[k]];
      float visible = form_factors[k] * visibilities[k];
      sum += visible * (float4)(from.xyz, 0.0f);
      linked += from.w * (float2)(form_factors[k], visible);
    }
  }
  partial[local_id] = sum;
  partial_linked[local_id] = linked;
  for (int span = GATHER_LANES / 2; span > 0; span >>= 1) {
    barrier(CLK_LOCAL_MEM_FENCE);
    if (lane < span) {
      partial[local_id] += partial[local_id + span];
      partial_linked[local_id] += partial_linked[local_id + span];
    }
  }
  if (lane == 0 && n < node_count) {
    gathered[n] = reflectance[n] * partial[local_id];
    linked_form_factors[n] = partial_linked[local_id];
  }
}

// Per-level node lists, in level order from the level sizes (which split_nodes keeps in the
// refine rounds' counts, hierarchy_refine.cl). The order inside a level is free: pull writes only
// its own node and reads only nodes of the level below.
#ifndef LEVEL_COUNT
#define LEVEL_COUNT 16
#endif

#ifndef ROUND_LEVELS_AT
#define ROUND_LEVELS_AT 4
#endif

#ifndef ROUND_CHANGE_AT
#define ROUND_CHANGE_AT 3
#endif

// The calling work-group's nodes filed in the per-level lists: the group counts its nodes per
// level in local memory and takes one range per level, the level's start (the sizes of the
// levels above it) plus what level_fill, a counter per level that starts at zero, hands out.
// One global atomic per group and level rather than one per node, which would all meet on a
// few counters. pull_top_levels zeroes the counters again. Every work-item of the group calls
// it (level -1 for none).
inline void file_by_level(int n, int level, __global const uint *round_counts,
                          __global uint *level_fill, __global int *level_nodes,
                          __local uint *group_counts, __local uint *group_bases) {
  int local_id = get_local_id(0);
  if (local_id < LEVEL_COUNT) group_counts[local_id] = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  uint rank = level >= 0 ? atomic_inc(&group_counts[level]) : 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (local_id < LEVEL_COUNT && group_counts[local_id] > 0) {
    uint start = 0;
    for (int above = 0; above < local_id; ++above) start += round_counts[ROUND_LEVELS_AT + above];
    group_bases[local_id] = start + atomic_add(&level_fill[local_id], group_counts[local_id]);
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (level >= 0) level_nodes[group_bases[level] + rank] = n;
}

#ifndef REDUCE_GROUP_SIZE
#define REDUCE_GROUP_SIZE 256
#endif

// Column sums in fixed point, so that their integer atomics add up to the same bits in any
// order: a link's share is below a few units, a sender's sum below 1,024.
#define COLUMN_FIXED_POINT 4194304.0f

// The slots of sum_columns's table of senders per work-group, and how many it probes for one.
#define COLUMN_SLOTS 128
#define COLUMN_PROBES 8

// The column sums of hr_column_normalization, before pull_leaves: each link adds its
// receiver's area (times the mean row scale of its leaves, which the last pull left in the
// ambient gains' w, for a receiver that is not a leaf; times the scale of its own links,
// hr_own_normalization, left in the sent gains' w, for a leaf) times F over its sender's area to the
// sender's sum (zeroed by add_ambient, or made zero with the node). A work-group first adds its
// links' shares per sender in a table in local memory, then each sender's total to its sum: a
// few senders (an emitter's nodes) send through most links, and one global atomic per link on
// their sums serialized the launch. A link whose sender finds
// no slot adds to the global sum itself. Integer sums: the same bits in any order.
__kernel __attribute__((reqd_work_group_size(REDUCE_GROUP_SIZE, 1, 1))) void sum_columns(
    PARAMS_OF(SUM_COLUMNS_ARGS)) {
  __local int slot_sender[COLUMN_SLOTS];
  __local uint slot_sum[COLUMN_SLOTS];
  int local_id = get_local_id(0);
  for (int i = local_id; i < COLUMN_SLOTS; i += REDUCE_GROUP_SIZE) {
    slot_sender[i] = -1;
    slot_sum[i] = 0u;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  int k = get_global_id(0);
  if (k < link_count) {
    int a = receivers[k];
    int s = senders[k];
    float weight = areas[a] * (first_child[a] < 0 ? sent_gains[a].w : ambient_gains[a].w);
    uint share = convert_uint_sat_rte(weight * form_factors[k] / areas[s] * COLUMN_FIXED_POINT);
    bool placed = false;
    for (int probe = 0; probe < COLUMN_PROBES && !placed; ++probe) {
      int slot = (int)(((uint)s * 2654435761u + (uint)probe) % COLUMN_SLOTS);
      int owner = atomic_cmpxchg(&slot_sender[slot], -1, s);
      if (owner == -1 || owner == s) {
        atomic_add(&slot_sum[slot], share);
        placed = true;
      }
    }
    if (!placed) atomic_add(&column_sums[s], share);
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int i = local_id; i < COLUMN_SLOTS; i += REDUCE_GROUP_SIZE) {
    if (slot_sender[i] >= 0) atomic_add(&column_sums[slot_sender[i]], slot_sum[i]);
  }
}

// What pull_leaves sums over a group's leaves (the first pass of the iteration's sums,
// pull_top_levels the rest): A |B_new - B_old| summed over the channels, A (B_new - B_old) and
// A (1 - ambient gain) per channel, and A (the sums of shared/ambient_correction.h).
#define SUM_CHANGE 0
#define SUM_STEP 1
#define SUM_ESCAPE 4
#define SUM_AREA 7

// Push and the leaves' part of pull in one launch: a leaf's B becomes E plus its own Bg plus
// what it inherits, every ancestor's Bg summed from the root down (as pushing level by level
// would, so the same bits), scaled by hr_link_normalization of its scene form factor, its own
// links' F and the inherited links' F (their linked_form_factors summed the same way); its own
// Bg is scaled by hr_own_normalization (1 unless it inherits nothing). Its ambient gain is rho
// times the F V of its own links and of the inherited ones, each scaled (and its w the
// inherited scale). It sends t B, t (with balance_columns) a step (hr_column_step) from its
// last t towards hr_column_normalization of its scene form factor and its and its ancestors'
// column sums (else its last t); its sent gains' w keeps the own scale for sum_columns. Only
// leaves use the pushed sums, so no node's Bg is written. The leaves'
// sums (SUM_*) are summed over each group's nodes in a fixed tree into
// change_sums[8 group, 8 group + 8).
// With list_levels, the nodes are also filed in the per-level lists for pull_level and
// pull_top_levels (file_by_level; the order inside a level is free: a pull writes only its own
// node and reads only nodes below it).
__kernel __attribute__((reqd_work_group_size(REDUCE_GROUP_SIZE, 1, 1))) void pull_leaves(
    PARAMS_OF(PULL_LEAVES_ARGS)) {
  __local float8 partial[REDUCE_GROUP_SIZE];
  __local uint group_counts[LEVEL_COUNT];
  __local uint group_bases[LEVEL_COUNT];
  int n = get_global_id(0);
  int local_id = get_local_id(0);
  // Every work-item passes the filing's barriers, filing nothing unless listing.
  file_by_level(n, list_levels && n < node_count ? levels[n] : -1, round_counts, level_fill,
                level_nodes, group_counts, group_bases);
  float8 sums = (float8)(0.0f);
  if (n < node_count && first_child[n] < 0) {
    int ancestors[LEVEL_COUNT];
    int depth = 0;
    for (int p = parents[n]; p >= 0 && depth < LEVEL_COUNT; p = parents[p]) {
      ancestors[depth++] = p;
    }
    float4 inherited = (float4)(0.0f);
    float2 inherited_linked = (float2)(0.0f);
    float column = 0.0f;
    if (depth > 0) {
      inherited = gathered[ancestors[depth - 1]];
      inherited_linked = linked_form_factors[ancestors[depth - 1]];
      column = (float)column_sums[ancestors[depth - 1]];
      for (int k = depth - 2; k >= 0; --k) {
        inherited = gathered[ancestors[k]] + inherited;
        inherited_linked = linked_form_factors[ancestors[k]] + inherited_linked;
        column = (float)column_sums[ancestors[k]] + column;
      }
    }
    column = ((float)column_sums[n] + column) / COLUMN_FIXED_POINT;
    float2 own_linked = linked_form_factors[n];
    float scale =
        hr_link_normalization(scene_form_factors[n], own_linked.x, inherited_linked.x);
    float own = hr_own_normalization(scene_form_factors[n], own_linked.x, inherited_linked.x);
    float4 b = emission[n] + own * gathered[n] + scale * inherited;
    float4 gain = reflectance[n] * (own * own_linked.y + scale * inherited_linked.y);
    gain.w = scale;
    float4 step = b - radiosity[n];
    float4 difference = fabs(step);
    float area = areas[n];
    sums.s0 = area * (difference.x + difference.y + difference.z);
    sums.s123 = area * step.xyz;
    sums.s456 = area * ((float3)(1.0f) - gain.xyz);
    sums.s7 = area;
    radiosity[n] = b;
    ambient_gains[n] = gain;
    float t = balance_columns
                  ? hr_column_step(sent[n].w, hr_column_normalization(scene_form_factors[n], column))
                  : sent[n].w;
    sent[n] = (float4)(t * b.xyz, t);
    sent_gains[n] = (float4)(t * gain.xyz, own);
  }
  partial[local_id] = sums;
  GROUP_TREE_SUM(partial, local_id, REDUCE_GROUP_SIZE);
  if (local_id == 0) vstore8(partial[0], get_group_id(0), change_sums);
}

// The area-weighted mean of the children's values (B, ambient gains).
inline float4 children_mean(int first, __global const float *areas,
                            __global const float4 *values) {
  float4 power = (float4)(0.0f);
  float area = 0.0f;
  for (int c = first; c < first + HR_CHILD_COUNT; ++c) {
    power += areas[c] * values[c];
    area += areas[c];
  }
  return power / area;
}

// An interior node's B, ambient gain (its w the mean row scale) and what it sends (its w the
// mean column scale), pulled from its children.
inline void pull_node(int n, int first, __global const float *areas, __global float4 *radiosity,
                      PARAMS_OF(PULLED_ARGS)) {
  radiosity[n] = children_mean(first, areas, radiosity);
  ambient_gains[n] = children_mean(first, areas, ambient_gains);
  sent[n] = children_mean(first, areas, sent);
  sent_gains[n] = children_mean(first, areas, sent_gains);
}

// The sum of the eight floats of change_sums that each of `count` groups left, by one whole
// work-group, in a fixed order (each work-item its stride, then a tree): the same bits on every
// run.
inline float8 group_sum(int count, __global const float *change_sums, __local float8 *partial) {
  int local_id = get_local_id(0);
  float8 sum = (float8)(0.0f);
  for (int i = local_id; i < count; i += REDUCE_GROUP_SIZE) sum += vload8(i, change_sums);
  partial[local_id] = sum;
  GROUP_TREE_SUM(partial, local_id, REDUCE_GROUP_SIZE);
  barrier(CLK_LOCAL_MEM_FENCE);
  return partial[0];
}

// Pull of the interior nodes after pull_leaves, from the deepest level up: B and the ambient
// gain become the area-weighted means of the children's. With two_levels, the interior
// children first (from theirs, one level deeper), so a launch covers two levels; each child has
// one parent, so no two work-items write the same node.
__kernel __attribute__((reqd_work_group_size(REDUCE_GROUP_SIZE, 1, 1))) void pull_level(
    PARAMS_OF(PULL_LEVEL_ARGS)) {
  int i = get_global_id(0);
  if (i >= count) return;
  int n = level_nodes[first + i];
  int child = first_child[n];
  if (child < 0) return;
  if (two_levels) {
    for (int c = child; c < child + HR_CHILD_COUNT; ++c) {
      if (first_child[c] >= 0) {
        pull_node(c, first_child[c], areas, radiosity, NAMES_OF(PULLED_ARGS));
      }
    }
  }
  pull_node(n, child, areas, radiosity, NAMES_OF(PULLED_ARGS));
}

// The last pull of an iteration, by one work-group: the interior nodes of the levels
// [0, top_levels), from the deepest of them up (the few nodes of the top levels take one launch
// instead of one per two levels; their sizes from the round's counts), then the groups' sums:
// the change of B into the round's counts (a float's bits, in a fixed order), which the next
// read brings back, and the scale of the ambient step (ambient_scale, per channel) for
// add_ambient; the counters of file_by_level zeroed for the next listing.
__kernel __attribute__((reqd_work_group_size(REDUCE_GROUP_SIZE, 1, 1))) void pull_top_levels(
    PARAMS_OF(PULL_TOP_LEVELS_ARGS)) {
  __local float8 partial[REDUCE_GROUP_SIZE];
  int local_id = get_local_id(0);
  uint first = 0;
  for (int level = 0; level < top_levels; ++level) first += round_counts[ROUND_LEVELS_AT + level];
  for (int level = top_levels - 1; level >= 0; --level) {
    uint count = round_counts[ROUND_LEVELS_AT + level];
    first -= count;
    for (uint i = local_id; i < count; i += REDUCE_GROUP_SIZE) {
      int n = level_nodes[first + i];
      int child = first_child[n];
      if (child >= 0) pull_node(n, child, areas, radiosity, NAMES_OF(PULLED_ARGS));
    }
    // The level above reads these nodes.
    barrier(CLK_GLOBAL_MEM_FENCE);
  }
  float8 sums = group_sum(change_groups, change_sums, partial);
  if (local_id == 0) {
    round_counts[ROUND_CHANGE_AT] = as_uint(sums.s0);
    *ambient = (float4)(ambient_scale(sums.s1, sums.s4, sums.s7),
                        ambient_scale(sums.s2, sums.s5, sums.s7),
                        ambient_scale(sums.s3, sums.s6, sums.s7), 0.0f);
  }
  if (local_id < LEVEL_COUNT) level_fill[local_id] = 0;
}

// The ambient step (shared/ambient_correction.h) after the pull: every node's B gains its
// ambient gain times the scale pull_top_levels left (what it sends, t times that), down to no
// less than 0 (ambient_step_of); the column sums are zeroed for the next iteration's sum_columns.
__kernel void add_ambient(PARAMS_OF(ADD_AMBIENT_ARGS)) {
  int n = get_global_id(0);
  if (n >= node_count) return;
  float4 scale = *ambient;
  float4 b = radiosity[n];
  float4 gain = ambient_gains[n];
  radiosity[n] = (float4)(ambient_step_of(b.x, scale.x, gain.x),
                          ambient_step_of(b.y, scale.y, gain.y),
                          ambient_step_of(b.z, scale.z, gain.z), b.w);
  float4 t_b = sent[n];
  float4 sent_gain = sent_gains[n];
  sent[n] = (float4)(ambient_step_of(t_b.x, scale.x, sent_gain.x),
                     ambient_step_of(t_b.y, scale.y, sent_gain.y),
                     ambient_step_of(t_b.z, scale.z, sent_gain.z), t_b.w);
  column_sums[n] = 0u;
}

// The scene's radiated power, sum A B over the channels, by one work-group from the roots
// (whose B the pull made the area-weighted means of their leaves'), in a fixed order: the
// scale of the oracle's thresholds (hierarchy_oracle.cl).
__kernel __attribute__((reqd_work_group_size(REDUCE_GROUP_SIZE, 1, 1))) void sum_radiated_power(
    PARAMS_OF(SUM_RADIATED_POWER_ARGS)) {
  __local float partial[REDUCE_GROUP_SIZE];
  int local_id = get_local_id(0);
  float sum = 0.0f;
  for (int r = local_id; r < root_count; r += REDUCE_GROUP_SIZE) {
    float4 b = radiosity[r];
    sum += areas[r] * (b.x + b.y + b.z);
  }
  partial[local_id] = sum;
  GROUP_TREE_SUM(partial, local_id, REDUCE_GROUP_SIZE);
  if (local_id == 0) *radiated_power = partial[0];
}

// A change of the materials (live mode): every node below the roots takes rho and E of its
// root, which the host has written, as split_nodes gives a child its parent's.
__kernel void inherit_materials(PARAMS_OF(INHERIT_MATERIALS_ARGS)) {
  int n = root_count + get_global_id(0);
  if (n >= node_count) return;
  int root = parents[n];
  while (root >= root_count) root = parents[root];
  reflectance[n] = reflectance[root];
  emission[n] = emission[root];
}
