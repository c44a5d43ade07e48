// Form factors and visibility of candidate links between hierarchy nodes: only the links a
// refine round makes (or the root pairs) are evaluated, and a round's replacements are then
// decided by the oracle (hierarchy_oracle.cl). Nodes are
// read through MESH_ARGS (shared/kernel_args.h), which the node arrays match. The formulas are the
// CPU's (LinkEvaluator in solve/cpu/hierarchical.cpp): hr_link_form_factor and the rays of
// hr_ray_counts.

#include "shared/hierarchy_kernel_args.h"
#include "shared/sampling.h"
#include "shared/hierarchy_geometry.h"
#include "shared/hierarchical_link.h"
#include "common.cl"
#include "hierarchy_oracle.cl"

// V of a candidate whose rays are still to be cast: candidate_value leaves it, the rays
// (candidate_visibility, replace_links) replace it.
#define VISIBILITY_UNTRACED (-1.0f)

// Lanes that cast one candidate's rays together (lane k casts rays k, k + RAY_LANES, ...): a
// round of a few hundred candidates still fills the device, and a candidate's rays, which start
// and end on the same two nodes, traverse the BVH side by side.
#ifndef RAY_LANES
#define RAY_LANES 16
#endif
#ifndef RAY_GROUP_SIZE
#define RAY_GROUP_SIZE 256
#endif
#define RAY_CANDIDATES_PER_GROUP (RAY_GROUP_SIZE / RAY_LANES)

// Whether a polygon other than the two nodes' own may cross a segment between them. Such a
// segment lies in the convex hull of the nodes' corners, so a polygon cannot cross it when its
// BVH leaf misses the hull's bounding box, or when every face plane of it has all the corners
// on one side. The margin (1e-5 of the coordinates' magnitude, far above float rounding) makes
// the test err towards tracing: where it says no, no ray could be blocked, and the CPU's shaft
// test (solve/cpu/hierarchical.cpp) also finds V = 1.
inline bool may_be_blocked(const float3 *points, int point_count, int skip_a, int skip_b,
                           PARAMS_OF(BVH_ARGS)) {
  float3 lower = points[0], upper = points[0];
  float magnitude = 0.0f;
  for (int k = 0; k < point_count; ++k) {
    lower = fmin(lower, points[k]);
    upper = fmax(upper, points[k]);
    magnitude = fmax(magnitude, length(points[k]));
  }
  BvhQuery q;
  q.kind = BVH_QUERY_HULL;
  q.points = points;
  q.point_count = point_count;
  q.margin = 1e-5f * (magnitude + length(upper - lower));
  q.lower = lower - q.margin;
  q.upper = upper + q.margin;
  return bvh_any_polygon(&q, skip_a, skip_b, NAMES_OF(BVH_ARGS));
}

// F from receiver r to sender s without occlusion (0 for a node and itself), and V where no
// ray is needed: 0 where F is 0, 1 where nothing can block the pair (or rays is 0), otherwise
// VISIBILITY_UNTRACED for the rays.
inline float2 candidate_value(int r, int s, int kind, int receiver_samples, int rays,
                              PARAMS_OF(MESH_ARGS), PARAMS_OF(BVH_ARGS)) {
  if (r == s) return (float2)(0.0f);
  ff_vec3 r_corners[4], s_corners[4];
  load_corners(corners, r, r_corners);
  load_corners(corners, s, s_corners);
  int r_count = corner_counts[r], s_count = corner_counts[s];
  float f = hr_link_form_factor(r_corners, r_count, normals[r].xyz, centroids[r].xyz, areas[r],
                                s_corners, s_count, normals[s].xyz, centroids[s].xyz, areas[s],
                                kind, receiver_samples);
  float v = 0.0f;
  if (f > 0.0f) {
    float3 hull[8];
    for (int k = 0; k < r_count; ++k) hull[k] = r_corners[k];
    for (int k = 0; k < s_count; ++k) hull[r_count + k] = s_corners[k];
    bool blockable = rays > 0 && may_be_blocked(hull, r_count + s_count, surfaces[r], surfaces[s],
                                                NAMES_OF(BVH_ARGS));
    v = blockable ? VISIBILITY_UNTRACED : 1.0f;
  }
  return (float2)(f, v);
}

// candidate_value for given pairs (the root pairs of the initial linking).
__kernel void candidate_form_factors(PARAMS_OF(CANDIDATE_FORM_FACTORS_ARGS)) {
  int i = get_global_id(0);
  if (i >= count) return;
  float2 value = candidate_value(candidate_receivers[i], candidate_senders[i], form_factor_kind,
                                 receiver_samples, rays, NAMES_OF(MESH_ARGS), NAMES_OF(BVH_ARGS));
  form_factors[i] = value.x;
  visibilities[i] = value.y;
}

// How many of a launch's `bound` candidates there are: four per link the round refined (the
// round's counts at refined_at), or none when they exceed the bound or the round's children
// did not fit the node arrays' room (split_nodes made none; node_count is the count before
// them). The host may launch before it reads the counts, over a guess, and redoes a round that
// did not fit.
inline int candidate_count(int bound, __global const uint *round_counts, int refined_at,
                           int node_count, int node_room) {
  ulong candidates = HR_CHILD_COUNT * (ulong)round_counts[refined_at];
  bool children = round_counts[refined_at + COUNTER_SPLITS] == 0u ||
                  splits_fit(round_counts, refined_at, node_count, node_room);
  return candidates <= (ulong)bound && children ? (int)candidates : 0;
}

// Lane `lane`'s share of the `rays` segments between stratified points of nodes a and b: how
// many are unblocked, how many count (each end in front of the other node's plane), and how
// many of those are unblocked. Side 0 is the lower id and the seed the unordered pair, so
// (a, b) and (b, a) cast the same rays.
inline int3 lane_ray_tally(int a, int b, int rays, int lane, PARAMS_OF(MESH_ARGS),
                           PARAMS_OF(BVH_ARGS)) {
  const ElementPair pair = element_pair(a, b, corners, corner_counts);
  int low = pair.low, high = pair.high;
  float3 low_normal = normals[low].xyz, high_normal = normals[high].xyz;
  float3 low_centroid = centroids[low].xyz, high_centroid = centroids[high].xyz;
  float tolerance = hr_plane_tolerance(low_centroid, areas[low], high_centroid, areas[high]);
  vs_u64 seed = vs_pair_seed((vs_u32)low, (vs_u32)high);
  int3 tally = (int3)(0);
  for (int k = lane; k < rays; k += RAY_LANES) {
    float3 from, to;
    pair_segment(&pair, seed, k, rays, &from, &to);
    int open = !segment_occluded(from, to, surfaces[low], surfaces[high], NAMES_OF(BVH_ARGS));
    int counts =
        hr_ray_counts(from, low_normal, low_centroid, to, high_normal, high_centroid, tolerance);
    tally += (int3)(open, counts, open & counts);
  }
  return tally;
}

// The rays of a work-group's `traced` candidates, listed in traced_slots (their places in
// pair_receivers, pair_senders and pair_values), RAY_CANDIDATES_PER_GROUP at a time with
// RAY_LANES work-items each: each one's V replaces its pair_values' .y. Every work-item of the
// group calls it; the lanes' integer tallies are summed in local memory, so the order of the
// atomics does not matter.
inline void trace_listed(int traced, __local const int *traced_slots,
                         __local const int *pair_receivers, __local const int *pair_senders,
                         __local float2 *pair_values, int rays, PARAMS_OF(MESH_ARGS),
                         PARAMS_OF(BVH_ARGS), __local int *unblocked, __local int *counted,
                         __local int *unblocked_counted) {
  int lane = get_local_id(0) % RAY_LANES;
  int slot = get_local_id(0) / RAY_LANES;
  for (int first = 0; first < traced; first += RAY_CANDIDATES_PER_GROUP) {
    int listed = first + slot;
    if (lane == 0) {
      unblocked[slot] = 0;
      counted[slot] = 0;
      unblocked_counted[slot] = 0;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    if (listed < traced) {
      int j = traced_slots[listed];
      int3 tally = lane_ray_tally(pair_receivers[j], pair_senders[j], rays, lane,
                                  NAMES_OF(MESH_ARGS), NAMES_OF(BVH_ARGS));
      atomic_add(&unblocked[slot], tally.x);
      atomic_add(&counted[slot], tally.y);
      atomic_add(&unblocked_counted[slot], tally.z);
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    if (listed < traced && lane == 0) {
      pair_values[traced_slots[listed]].y =
          counted[slot] > 0 ? (float)unblocked_counted[slot] / (float)counted[slot]
                            : (float)unblocked[slot] / (float)rays;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
  }
}

// V of each candidate of [0, count) left VISIBILITY_UNTRACED (the root pairs),
// RAY_CANDIDATES_PER_GROUP per group of RAY_GROUP_SIZE, their rays cast by trace_listed.
__kernel __attribute__((reqd_work_group_size(RAY_GROUP_SIZE, 1, 1))) void candidate_visibility(
    PARAMS_OF(CANDIDATE_VISIBILITY_ARGS)) {
  __local int pair_receivers[RAY_CANDIDATES_PER_GROUP];
  __local int pair_senders[RAY_CANDIDATES_PER_GROUP];
  __local float2 pair_values[RAY_CANDIDATES_PER_GROUP];
  __local int traced_slots[RAY_CANDIDATES_PER_GROUP];
  __local int traced;
  __local int unblocked[RAY_CANDIDATES_PER_GROUP];
  __local int counted[RAY_CANDIDATES_PER_GROUP];
  __local int unblocked_counted[RAY_CANDIDATES_PER_GROUP];
  int local_id = get_local_id(0);
  if (local_id == 0) traced = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  int i = get_group_id(0) * RAY_CANDIDATES_PER_GROUP + local_id;
  bool valid = local_id < RAY_CANDIDATES_PER_GROUP && i < count;
  if (valid) {
    pair_receivers[local_id] = candidate_receivers[i];
    pair_senders[local_id] = candidate_senders[i];
    pair_values[local_id] = (float2)(0.0f, visibilities[i]);
    if (visibilities[i] == VISIBILITY_UNTRACED) traced_slots[atomic_inc(&traced)] = local_id;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  trace_listed(traced, traced_slots, pair_receivers, pair_senders, pair_values, rays,
               NAMES_OF(MESH_ARGS), NAMES_OF(BVH_ARGS), unblocked, counted, unblocked_counted);
  if (valid) visibilities[i] = pair_values[local_id].y;
}

// A round's replacements, made and settled in one launch, up to `per_group` candidates per group
// of RAY_GROUP_SIZE (RAY_CANDIDATES_PER_GROUP times a power of two, at most RAY_GROUP_SIZE: the
// host packs more per group in rounds too large to run at once, so that the form factors, one
// work-item each, fill the groups). The launch's bound is a guess that the round's count may
// fall well short of, so the groups take the fewest per group, RAY_CANDIDATES_PER_GROUP times a
// power of two, that covers the count, spreading a small round over all of them.
// Candidate 4 slot + c replaces the refined link of that slot (refined_slots, into the refined
// links' arrays: the iteration's links for its first round, the round before's candidates for
// the others) by the link to the sender's child c (split sender) or from the receiver's child c
// (split receiver): the group's first work-items write their pairs and take F and V
// (candidate_value), then the untraced ones' rays are cast (trace_listed), and each candidate's
// work-item runs the oracle on it if it survives (F > 0; a fully occluded one too, for its F,
// hr_link_normalization): a kept one is added to the
// iteration's new links (at a place counted in round_counts[ROUND_ADDED_AT]), numbered among its
// receiver's by an integer atomic on `arrivals` (in any order: the merge, hierarchy_merge.cl,
// orders them), a refined one is named in refined_links for the next round, counted with the
// leaves it splits on the pair at `counters` and in split_counts.
// The candidates are [0, candidate_count(...)). What the oracle counts on must be zero first,
// and the launch cannot clear what it counts on, so it clears what the round before counted on
// for the round after: the first work-item the pair at `spent_counters` (rounds take three pairs
// in turn), and when the round goes ahead (its children made) the work-items the split counts
// of the round's own flags, [0, node_room / SPLIT_BLOCK] of spent_split_counts (two arrays in
// turn); a round redone after its read still finds them.
__kernel __attribute__((reqd_work_group_size(RAY_GROUP_SIZE, 1, 1))) void replace_links(
    PARAMS_OF(REPLACE_LINKS_ARGS)) {
  __local int pair_receivers[RAY_GROUP_SIZE];
  __local int pair_senders[RAY_GROUP_SIZE];
  __local float2 pair_values[RAY_GROUP_SIZE];
  __local int traced_slots[RAY_GROUP_SIZE];
  __local int traced;
  __local int unblocked[RAY_CANDIDATES_PER_GROUP];
  __local int counted[RAY_CANDIDATES_PER_GROUP];
  __local int unblocked_counted[RAY_CANDIDATES_PER_GROUP];
  int count = candidate_count(bound, round_counts, refined_at, node_count, node_room);
  if (get_global_id(0) == 0) {
    round_counts[spent_counters + COUNTER_REFINED] = 0;
    round_counts[spent_counters + COUNTER_SPLITS] = 0;
  }
  if (count > 0) {
    // size_t: a launch of 16 work-items per candidate may pass 2^31 of them.
    for (size_t b = get_global_id(0); b <= (size_t)(node_room / SPLIT_BLOCK);
         b += get_global_size(0)) {
      spent_split_counts[b] = 0u;
    }
  }
  int local_id = get_local_id(0);
  if (local_id == 0) traced = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  int packed = RAY_CANDIDATES_PER_GROUP;
  while (packed < per_group && (size_t)packed * get_num_groups(0) < (size_t)count) packed *= 2;
  // size_t: the last groups' first candidates may pass INT_MAX (the valid ones do not).
  size_t i = get_group_id(0) * (size_t)packed + local_id;
  bool valid = local_id < packed && i < (size_t)count;
  int r = 0, s = 0;
  float2 value = (float2)(0.0f);
  if (valid) {
    int k = refined_slots[i / HR_CHILD_COUNT];
    int c = i % HR_CHILD_COUNT;
    r = receivers[k];
    s = senders[k];
    if (refined_decisions[k] == HR_SPLIT_SENDER) {
      s = first_child[s] + c;
    } else {
      r = first_child[r] + c;
    }
    candidate_receivers[i] = r;
    candidate_senders[i] = s;
    value = candidate_value(r, s, form_factor_kind, receiver_samples, rays, NAMES_OF(MESH_ARGS),
                            NAMES_OF(BVH_ARGS));
    pair_receivers[local_id] = r;
    pair_senders[local_id] = s;
    pair_values[local_id] = value;
    if (value.y == VISIBILITY_UNTRACED) traced_slots[atomic_inc(&traced)] = local_id;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  trace_listed(traced, traced_slots, pair_receivers, pair_senders, pair_values, rays,
               NAMES_OF(MESH_ARGS), NAMES_OF(BVH_ARGS), unblocked, counted, unblocked_counted);
  if (!valid) return;
  float form_factor = value.x;
  float visibility = pair_values[local_id].y;
  if (!(form_factor > 0.0f)) return;
  if (decide((int)i, r, s, form_factor, visibility, areas, NAMES_OF(ORACLE_ARGS), decisions,
             refined_links) != HR_KEEP) {
    return;
  }
  uint added = atomic_inc(&round_counts[ROUND_ADDED_AT]);
  added_receivers[added] = r;
  added_senders[added] = s;
  added_form_factors[added] = form_factor;
  added_visibilities[added] = visibility;
  arrival_numbers[added] = atomic_inc(&arrivals[r]);
}
