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
  int stack[TRAVERSAL_STACK_SIZE];
  int depth = 0;
  stack[depth++] = 0;
  while (depth > 0) {
    int index = stack[--depth];
    float4 node_low = node_lower[index], node_high = node_upper[index];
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
  float3 hull[8];
  for (int k = 0; k < low_count; ++k) hull[k] = low_corners[k];
  for (int k = 0; k < high_count; ++k) hull[low_count + k] = high_corners[k];
  if (!may_be_blocked(hull, low_count + high_count, surfaces[low], surfaces[high], BVH_PASS)) {
    return 1.0f;
  }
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
    if (hr_ray_counts(from, low_normal, low_centroid, to, high_normal, high_centroid, tolerance)) {
      ++counted;
      unblocked_counted += open;
    }
  }
  return counted > 0 ? (float)unblocked_counted / (float)counted : (float)unblocked / (float)rays;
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
