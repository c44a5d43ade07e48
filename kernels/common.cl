// Helpers shared by the kernels: element access, ray casting through the flat BVH, visibility.
//
// Every kernel file is compiled with host/shared/formfactor.h and pair_formfactor.h,
// host/shared/sampling.h, the hierarchy headers, this file and block_scan.cl in front of it
// (the host concatenates them, host/cl/kernel_source.cpp), so it builds on its own.

// MESH_ARGS and BVH_ARGS are lists of shared/kernel_args.h. Where bvh_indices' header names
// each array's start:
#define BVH_FACE_PLANES_AT 0
#define BVH_EDGE_PLANES_AT 1
#define BVH_ORDER_AT 2
#define BVH_POLYGON_FACES_AT 3
#define BVH_FACE_EDGES_AT 4
#define BVH_HEADER_SIZE 8

inline __global const int2 *bvh_node_links(__global const int *bvh_indices) {
  return (__global const int2 *)(bvh_indices + BVH_HEADER_SIZE);
}

// Must match PolygonBvh: end margin of segments, traversal stack depth.
#define SEGMENT_END_MARGIN 1e-6f
#define TRAVERSAL_STACK_SIZE 64

inline void load_corners(__global const float4 *corners, int element, ff_vec3 *out) {
  for (int k = 0; k < 4; ++k) out[k] = corners[4 * element + k].xyz;
}

inline bool ray_hits_box(float3 origin, float3 direction, float4 lower, float4 upper, float t_lo,
                         float t_hi) {
  float o[3] = {origin.x, origin.y, origin.z};
  float d[3] = {direction.x, direction.y, direction.z};
  float lo[3] = {lower.x, lower.y, lower.z};
  float hi[3] = {upper.x, upper.y, upper.z};
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0.0f) {
      if (o[axis] < lo[axis] || o[axis] > hi[axis]) return false;
      continue;
    }
    float inverse = 1.0f / d[axis];
    float t_near = (lo[axis] - o[axis]) * inverse;
    float t_far = (hi[axis] - o[axis]) * inverse;
    if (t_near > t_far) {
      float swap = t_near;
      t_near = t_far;
      t_far = swap;
    }
    t_lo = fmax(t_lo, t_near);
    t_hi = fmin(t_hi, t_far);
    if (t_lo > t_hi) return false;
  }
  return true;
}

// True when polygon p is crossed by origin + t direction for some t in [t_lo, t_hi].
inline bool polygon_hit(int p, float3 origin, float3 direction, float t_lo, float t_hi,
                        __global const int *polygon_faces, __global const float4 *face_planes,
                        __global const int2 *face_edges, __global const float4 *edge_planes) {
  for (int f = polygon_faces[p]; f < polygon_faces[p + 1]; ++f) {
    float4 plane = face_planes[f];
    float approach = dot(plane.xyz, direction);
    if (approach == 0.0f) continue;
    float t = (plane.w - dot(plane.xyz, origin)) / approach;
    if (t < t_lo || t > t_hi) continue;
    float3 point = origin + t * direction;
    int2 edges = face_edges[f];
    bool inside = true;
    for (int e = edges.x; inside && e < edges.x + edges.y; ++e) {
      inside = dot(edge_planes[e].xyz, point) >= edge_planes[e].w;
    }
    if (inside) return true;
  }
  return false;
}

// PolygonBvh::occluded on the device.
inline bool segment_occluded(float3 a, float3 b, int skip_a, int skip_b,
                             PARAMS_OF(BVH_ARGS)) {
  float3 direction = b - a;
  const float t_lo = SEGMENT_END_MARGIN;
  const float t_hi = 1.0f - SEGMENT_END_MARGIN;
  __global const int2 *node_links = bvh_node_links(bvh_indices);
  __global const int *primitive_order = bvh_indices + bvh_indices[BVH_ORDER_AT];
  __global const int *polygon_faces = bvh_indices + bvh_indices[BVH_POLYGON_FACES_AT];
  __global const float4 *face_planes = bvh_vectors + bvh_indices[BVH_FACE_PLANES_AT];
  __global const int2 *face_edges =
      (__global const int2 *)(bvh_indices + bvh_indices[BVH_FACE_EDGES_AT]);
  __global const float4 *edge_planes = bvh_vectors + bvh_indices[BVH_EDGE_PLANES_AT];
  int stack[TRAVERSAL_STACK_SIZE];
  int depth = 0;
  stack[depth++] = 0;
  while (depth > 0) {
    int index = stack[--depth];
    if (!ray_hits_box(a, direction, bvh_vectors[2 * index], bvh_vectors[2 * index + 1], t_lo,
                      t_hi)) {
      continue;
    }
    int2 links = node_links[index];
    if (links.y == 0) {
      stack[depth++] = links.x;
      stack[depth++] = index + 1;
      continue;
    }
    for (int i = links.x; i < links.x + links.y; ++i) {
      int p = primitive_order[i];
      if (p == skip_a || p == skip_b) continue;
      if (polygon_hit(p, a, direction, t_lo, t_hi, polygon_faces, face_planes, face_edges,
                      edge_planes)) {
        return true;
      }
    }
  }
  return false;
}

// ElementVisibility::between on the device: the unblocked fraction of `rays` sample pairs.
inline float element_visibility(int a, int b, int rays, PARAMS_OF(MESH_ARGS),
                               PARAMS_OF(BVH_ARGS)) {
  int low = min(a, b);
  int high = max(a, b);
  ff_vec3 low_corners[4], high_corners[4];
  load_corners(corners, low, low_corners);
  load_corners(corners, high, high_corners);
  int low_count = corner_counts[low], high_count = corner_counts[high];
  vs_u64 seed = vs_pair_seed((vs_u32)a, (vs_u32)b);
  int unblocked = 0;
  for (int k = 0; k < rays; ++k) {
    float u_low, v_low, u_high, v_high;
    vs_sample_uv(seed, 0, (vs_u32)k, (vs_u32)rays, &u_low, &v_low);
    vs_sample_uv(seed, 1, (vs_u32)k, (vs_u32)rays, &u_high, &v_high);
    float3 from = ff_point_on(low_corners, low_count, u_low, v_low);
    float3 to = ff_point_on(high_corners, high_count, u_high, v_high);
    unblocked += !segment_occluded(from, to, surfaces[low], surfaces[high], NAMES_OF(BVH_ARGS));
  }
  return (float)unblocked / (float)rays;
}

// The arguments of the full-matrix couplings: the mesh, the BVH and each element's near-field
// scale (RadiosityProblem::near_scale).
#define COUPLING_ARGS \
  PARAMS_OF(MESH_ARGS), PARAMS_OF(BVH_ARGS), __global const float *near_scales
#define COUPLING_PASS NAMES_OF(MESH_ARGS), NAMES_OF(BVH_ARGS), near_scales

// F_receiver,sender V (full_matrix_form_factor times visibility) on the device; rays 0: no test.
inline float element_coupling(int receiver, int sender, int kind, int receiver_samples, int rays,
                              COUPLING_ARGS) {
  if (surfaces[receiver] == surfaces[sender]) return 0.0f;
  ff_vec3 receiver_corners[4], sender_corners[4];
  load_corners(corners, receiver, receiver_corners);
  load_corners(corners, sender, sender_corners);
  int receiver_count = corner_counts[receiver], sender_count = corner_counts[sender];
  float f;
  if (ff_near_pair(receiver_corners, receiver_count, centroids[receiver].xyz, sender_corners,
                   sender_count, centroids[sender].xyz)) {
    f = ff_reciprocal_form_factor(
            receiver_corners, receiver_count, normals[receiver].xyz, centroids[receiver].xyz,
            areas[receiver], receiver, sender_corners, sender_count, normals[sender].xyz,
            centroids[sender].xyz, areas[sender], sender, kind, receiver_samples) *
        near_scales[receiver];
  } else {
    f = ff_element_to_element(receiver_corners, receiver_count, normals[receiver].xyz,
                              centroids[receiver].xyz, sender_corners, sender_count,
                              normals[sender].xyz, centroids[sender].xyz, areas[sender], kind,
                              receiver_samples);
  }
  if (f > 0.0f && rays > 0) {
    f *= element_visibility(receiver, sender, rays, NAMES_OF(MESH_ARGS), NAMES_OF(BVH_ARGS));
  }
  return f;
}
