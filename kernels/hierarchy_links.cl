// Form factors and visibility of candidate links between hierarchy nodes: only the links a
// refine round makes (or the root pairs) are evaluated, and a round's replacements are then
// decided by the oracle (hierarchy_oracle.cl, which comes first in this program). Nodes are
// read through MESH_ARGS (common.cl), which the node arrays match. The formulas are the CPU's
// (LinkEvaluator in solve/cpu/hierarchical.cpp): hr_link_form_factor and the rays of
// hr_ray_counts.

// V of a candidate whose rays are still to be cast: candidate_form_factors leaves it,
// candidate_visibility replaces it.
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
                           BVH_ARGS) {
  float3 lower = points[0], upper = points[0];
  float magnitude = 0.0f;
  for (int k = 0; k < point_count; ++k) {
    lower = fmin(lower, points[k]);
    upper = fmax(upper, points[k]);
    magnitude = fmax(magnitude, length(points[k]));
  }
  float margin = 1e-5f * (magnitude + length(upper - lower));
  lower -= margin;
  upper += margin;
  __global const int2 *node_links = bvh_node_links(bvh_indices);
  __global const int *primitive_order = bvh_indices + bvh_indices[BVH_ORDER_AT];
  __global const int *polygon_faces = bvh_indices + bvh_indices[BVH_POLYGON_FACES_AT];
  __global const float4 *face_planes = bvh_vectors + bvh_indices[BVH_FACE_PLANES_AT];
  int stack[TRAVERSAL_STACK_SIZE];
  int depth = 0;
  stack[depth++] = 0;
  while (depth > 0) {
    int index = stack[--depth];
    float4 node_low = bvh_vectors[2 * index], node_high = bvh_vectors[2 * index + 1];
    if (any(node_low.xyz > upper) || any(node_high.xyz < lower)) continue;
    int2 links = node_links[index];
    if (links.y == 0) {
      stack[depth++] = links.x;
      stack[depth++] = index + 1;
      continue;
    }
    for (int i = links.x; i < links.x + links.y; ++i) {
      int p = primitive_order[i];
      if (p == skip_a || p == skip_b) continue;
      for (int f = polygon_faces[p]; f < polygon_faces[p + 1]; ++f) {
        float4 plane = face_planes[f];
        int above = 0, below = 0;
        for (int k = 0; k < point_count; ++k) {
          float height = dot(plane.xyz, points[k]) - plane.w;
          above += height > margin;
          below += height < -margin;
        }
        if (above < point_count && below < point_count) return true;
      }
    }
  }
  return false;
}

// F from receiver r to sender s without occlusion (0 for a node and itself), and V where no
// ray is needed: 0 where F is 0, 1 where nothing can block the pair (or rays is 0), otherwise
// VISIBILITY_UNTRACED for candidate_visibility.
inline void evaluate_candidate(int i, int r, int s, int kind, int receiver_samples, int rays,
                               MESH_ARGS, BVH_ARGS, __global float *form_factors,
                               __global float *visibilities) {
  if (r == s) {
    form_factors[i] = 0.0f;
    visibilities[i] = 0.0f;
    return;
  }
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
    bool blockable =
        rays > 0 && may_be_blocked(hull, r_count + s_count, surfaces[r], surfaces[s], BVH_PASS);
    v = blockable ? VISIBILITY_UNTRACED : 1.0f;
  }
  form_factors[i] = f;
  visibilities[i] = v;
}

// evaluate_candidate for given pairs (the root pairs of the initial linking).
__kernel void candidate_form_factors(int count, __global const int *candidate_receivers,
                                     __global const int *candidate_senders, int kind,
                                     int receiver_samples, int rays, MESH_ARGS, BVH_ARGS,
                                     __global float *form_factors, __global float *visibilities) {
  int i = get_global_id(0);
  if (i >= count) return;
  evaluate_candidate(i, candidate_receivers[i], candidate_senders[i], kind, receiver_samples, rays,
                     MESH_PASS, BVH_PASS, form_factors, visibilities);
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

// The four links that replace each refined link, candidate 4 slot + c for the link of that
// slot (refined_links, into the refined links' arrays: the iteration's links for its first
// round, the round before's candidates for the others): to the sender's child c (split sender)
// or from the receiver's child c (split receiver); their pairs are written for the later
// kernels, then evaluate_candidate. The first work-item clears the counters that the round's
// settle_replacements counts the next round on (`next_counters`), which the round before used;
// when the round goes ahead (its children made), the work-items clear the split counts of its
// flags, [0, node_room / SPLIT_BLOCK], for the leaves the next round flags.
__kernel void replacement_form_factors(int bound, __global uint *round_counts, int refined_at,
                                       int node_count, int node_room, int next_counters,
                                       __global uint *split_counts, __global const int *receivers,
                                       __global const int *senders, __global const uchar *decisions,
                                       __global const int *refined_links,
                                       __global const int *first_child,
                                       __global int *candidate_receivers,
                                       __global int *candidate_senders, int kind,
                                       int receiver_samples, int rays, MESH_ARGS, BVH_ARGS,
                                       __global float *form_factors, __global float *visibilities) {
  int i = get_global_id(0);
  if (i == 0) {
    round_counts[next_counters + COUNTER_REFINED] = 0;
    round_counts[next_counters + COUNTER_SPLITS] = 0;
  }
  int count = candidate_count(bound, round_counts, refined_at, node_count, node_room);
  if (count > 0) {
    for (int b = i; b <= node_room / SPLIT_BLOCK; b += get_global_size(0)) split_counts[b] = 0u;
  }
  if (i >= count) return;
  int k = refined_links[i / HR_CHILD_COUNT];
  int c = i % HR_CHILD_COUNT;
  int r = receivers[k];
  int s = senders[k];
  if (decisions[k] == HR_SPLIT_SENDER) {
    s = first_child[s] + c;
  } else {
    r = first_child[r] + c;
  }
  candidate_receivers[i] = r;
  candidate_senders[i] = s;
  evaluate_candidate(i, r, s, kind, receiver_samples, rays, MESH_PASS, BVH_PASS, form_factors,
                     visibilities);
}

// Lane `lane`'s share of the `rays` segments between stratified points of nodes a and b: how
// many are unblocked, how many count (each end in front of the other node's plane), and how
// many of those are unblocked. Side 0 is the lower id and the seed the unordered pair, so
// (a, b) and (b, a) cast the same rays.
inline int3 lane_ray_tally(int a, int b, int rays, int lane, MESH_ARGS, BVH_ARGS) {
  int low = min(a, b);
  int high = max(a, b);
  ff_vec3 low_corners[4], high_corners[4];
  load_corners(corners, low, low_corners);
  load_corners(corners, high, high_corners);
  int low_count = corner_counts[low], high_count = corner_counts[high];
  float3 low_normal = normals[low].xyz, high_normal = normals[high].xyz;
  float3 low_centroid = centroids[low].xyz, high_centroid = centroids[high].xyz;
  float tolerance = hr_plane_tolerance(low_centroid, areas[low], high_centroid, areas[high]);
  vs_u64 seed = vs_pair_seed((vs_u32)low, (vs_u32)high);
  int3 tally = (int3)(0);
  for (int k = lane; k < rays; k += RAY_LANES) {
    float u_low, v_low, u_high, v_high;
    vs_sample_uv(seed, 0, (vs_u32)k, (vs_u32)rays, &u_low, &v_low);
    vs_sample_uv(seed, 1, (vs_u32)k, (vs_u32)rays, &u_high, &v_high);
    float3 from = ff_point_on(low_corners, low_count, u_low, v_low);
    float3 to = ff_point_on(high_corners, high_count, u_high, v_high);
    int open = !segment_occluded(from, to, surfaces[low], surfaces[high], BVH_PASS);
    int counts =
        hr_ray_counts(from, low_normal, low_centroid, to, high_normal, high_centroid, tolerance);
    tally += (int3)(open, counts, open & counts);
  }
  return tally;
}

// V of candidate i of the calling group's slot (RAY_LANES work-items per candidate, slot
// get_local_id(0) / RAY_LANES): the rays' unblocked fraction of those that count (of all rays
// when none does) if it is `valid` and left VISIBILITY_UNTRACED, else the V it has. Every
// work-item of the group calls it; the lanes' integer tallies are summed in local memory, so
// the order of the atomics does not matter. Lane 0 gets the candidate's V.
inline float slot_visibility(int i, bool valid, __global const int *candidate_receivers,
                             __global const int *candidate_senders, int rays, MESH_ARGS, BVH_ARGS,
                             __global const float *visibilities, __local int *unblocked,
                             __local int *counted, __local int *unblocked_counted) {
  int lane = get_local_id(0) % RAY_LANES;
  int slot = get_local_id(0) / RAY_LANES;
  float visibility = valid ? visibilities[i] : 0.0f;
  bool traced = valid && visibility == VISIBILITY_UNTRACED;
  if (lane == 0) {
    unblocked[slot] = 0;
    counted[slot] = 0;
    unblocked_counted[slot] = 0;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (traced) {
    int3 tally = lane_ray_tally(candidate_receivers[i], candidate_senders[i], rays, lane, MESH_PASS,
                                BVH_PASS);
    atomic_add(&unblocked[slot], tally.x);
    atomic_add(&counted[slot], tally.y);
    atomic_add(&unblocked_counted[slot], tally.z);
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (!traced) return visibility;
  return counted[slot] > 0 ? (float)unblocked_counted[slot] / (float)counted[slot]
                           : (float)unblocked[slot] / (float)rays;
}

// V of each candidate of [0, count) left VISIBILITY_UNTRACED (the root pairs), RAY_LANES
// work-items per candidate in groups of RAY_GROUP_SIZE.
__kernel void candidate_visibility(int count, __global const int *candidate_receivers,
                                   __global const int *candidate_senders, int rays, MESH_ARGS,
                                   BVH_ARGS, __global float *visibilities) {
  __local int unblocked[RAY_CANDIDATES_PER_GROUP];
  __local int counted[RAY_CANDIDATES_PER_GROUP];
  __local int unblocked_counted[RAY_CANDIDATES_PER_GROUP];
  int i = get_group_id(0) * RAY_CANDIDATES_PER_GROUP + get_local_id(0) / RAY_LANES;
  bool valid = i < count;
  float visibility =
      slot_visibility(i, valid, candidate_receivers, candidate_senders, rays, MESH_PASS, BVH_PASS,
                      visibilities, unblocked, counted, unblocked_counted);
  if (valid && get_local_id(0) % RAY_LANES == 0) visibilities[i] = visibility;
}

// A round's replacements settled: V by rays where replacement_form_factors left it untraced
// (as candidate_visibility), then the oracle on each that survives (candidate_kept): a kept one
// is added to the iteration's new links (at a place counted in round_counts[ROUND_ADDED_AT]),
// numbered among its receiver's by an integer atomic on `arrivals` (in any order: the merge,
// hierarchy_merge.cl, orders them), a refined one is named in refined_links for the next round,
// whose counts go to the pair at `counters`. The candidates are [0, candidate_count(...)).
__kernel void settle_replacements(int bound, int refined_at, int node_count, int node_room,
                                  __global const int *candidate_receivers,
                                  __global const int *candidate_senders, int rays, MESH_ARGS,
                                  BVH_ARGS, __global const float *form_factors,
                                  __global float *visibilities, ORACLE_ARGS,
                                  __global uchar *decisions, __global int *refined_links,
                                  __global int *added_receivers, __global int *added_senders,
                                  __global float *added_form_factors,
                                  __global float *added_visibilities, __global uint *arrivals,
                                  __global uint *arrival_numbers) {
  __local int unblocked[RAY_CANDIDATES_PER_GROUP];
  __local int counted[RAY_CANDIDATES_PER_GROUP];
  __local int unblocked_counted[RAY_CANDIDATES_PER_GROUP];
  int i = get_group_id(0) * RAY_CANDIDATES_PER_GROUP + get_local_id(0) / RAY_LANES;
  bool valid = i < candidate_count(bound, round_counts, refined_at, node_count, node_room);
  float visibility =
      slot_visibility(i, valid, candidate_receivers, candidate_senders, rays, MESH_PASS, BVH_PASS,
                      visibilities, unblocked, counted, unblocked_counted);
  if (!valid || get_local_id(0) % RAY_LANES != 0) return;
  visibilities[i] = visibility;
  float form_factor = form_factors[i];
  if (!(form_factor > 0.0f && visibility > 0.0f)) return;
  int r = candidate_receivers[i];
  int s = candidate_senders[i];
  if (decide(i, r, s, form_factor, visibility, areas, ORACLE_VALUES, decisions, refined_links) !=
      HR_KEEP) {
    return;
  }
  uint added = atomic_inc(&round_counts[ROUND_ADDED_AT]);
  added_receivers[added] = r;
  added_senders[added] = s;
  added_form_factors[added] = form_factor;
  added_visibilities[added] = visibility;
  arrival_numbers[added] = atomic_inc(&arrivals[r]);
}
