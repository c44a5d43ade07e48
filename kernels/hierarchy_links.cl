// Form factors and visibility of candidate links between hierarchy nodes: only the links a
// refine round makes (or the root pairs) are evaluated. Nodes are read through MESH_ARGS
// (common.cl), which the node arrays match. The formulas are the CPU's (LinkEvaluator in
// solve/cpu/hierarchical.cpp): hr_link_form_factor and the rays of hr_ray_counts.

// F from receiver to sender without occlusion (0 for a node and itself).
__kernel void candidate_form_factors(int count, __global const int *candidate_receivers,
                                     __global const int *candidate_senders, int kind,
                                     int receiver_samples, MESH_ARGS,
                                     __global float *form_factors) {
  int i = get_global_id(0);
  if (i >= count) return;
  int r = candidate_receivers[i];
  int s = candidate_senders[i];
  if (r == s) {
    form_factors[i] = 0.0f;
    return;
  }
  ff_vec3 r_corners[4], s_corners[4];
  load_corners(corners, r, r_corners);
  load_corners(corners, s, s_corners);
  form_factors[i] = hr_link_form_factor(
      r_corners, corner_counts[r], normals[r].xyz, centroids[r].xyz, areas[r], s_corners,
      corner_counts[s], normals[s].xyz, centroids[s].xyz, areas[s], kind, receiver_samples);
}

// The unblocked fraction of `rays` segments between stratified points of nodes a and b that
// count (each end in front of the other node's plane; all of them when none does). Side 0 is
// the lower id and the seed the unordered pair, so (a, b) and (b, a) agree.
inline float node_visibility(int a, int b, int rays, MESH_ARGS, BVH_ARGS) {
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
  int unblocked = 0, counted = 0, unblocked_counted = 0;
  for (int k = 0; k < rays; ++k) {
    float u_low, v_low, u_high, v_high;
    vs_sample_uv(seed, 0, (vs_u32)k, (vs_u32)rays, &u_low, &v_low);
    vs_sample_uv(seed, 1, (vs_u32)k, (vs_u32)rays, &u_high, &v_high);
    float3 from = ff_point_on(low_corners, low_count, u_low, v_low);
    float3 to = ff_point_on(high_corners, high_count, u_high, v_high);
    int open = !segment_occluded(from, to, surfaces[low], surfaces[high], BVH_PASS);
    unblocked += open;
    if (hr_ray_counts(from, low_normal, low_centroid, to, high_normal, high_centroid,
                      tolerance)) {
      ++counted;
      unblocked_counted += open;
    }
  }
  return counted > 0 ? (float)unblocked_counted / (float)counted
                     : (float)unblocked / (float)rays;
}

// Visibility of each candidate that can exchange light (F > 0); rays 0: nothing occludes.
__kernel void candidate_visibility(int count, __global const int *candidate_receivers,
                                   __global const int *candidate_senders,
                                   __global const float *form_factors, int rays, MESH_ARGS,
                                   BVH_ARGS, __global float *visibilities) {
  int i = get_global_id(0);
  if (i >= count) return;
  float v = 0.0f;
  if (form_factors[i] > 0.0f) {
    v = rays > 0 ? node_visibility(candidate_receivers[i], candidate_senders[i], rays, MESH_PASS,
                                   BVH_PASS)
                 : 1.0f;
  }
  visibilities[i] = v;
}
