// Helpers shared by the kernels: element access, ray casting through the flat BVH, visibility.

#include "shared/kernel_args.h"
#include "shared/formfactor.h"
#include "shared/pair_formfactor.h"
#include "shared/sampling.h"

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

// What a walk of the BVH asks of the polygons: whether one crosses a segment, origin + t
// direction for some t in [t_lo, t_hi] (segment_occluded), or whether one may cross the convex
// hull of a few points: a face plane of it without every point more than `margin` on one side
// (may_be_blocked, hierarchy_links.cl), where the hull's box, widened by the margin, is
// [lower, upper].
#define BVH_QUERY_SEGMENT 0
#define BVH_QUERY_HULL 1
typedef struct {
  int kind;
  float3 origin, direction;
  float t_lo, t_hi;
  const float3 *points;
  int point_count;
  float3 lower, upper;
  float margin;
} BvhQuery;

// Whether a BVH node's box [lower, upper] may hold a polygon the query looks for.
inline bool query_meets_box(const BvhQuery *q, float4 lower, float4 upper) {
  if (q->kind == BVH_QUERY_SEGMENT) {
    return ray_hits_box(q->origin, q->direction, lower, upper, q->t_lo, q->t_hi);
  }
  return !any(lower.xyz > q->upper) && !any(upper.xyz < q->lower);
}

// Whether polygon p is one the query looks for.
inline bool query_meets_polygon(const BvhQuery *q, int p, __global const int *polygon_faces,
                                __global const float4 *face_planes,
                                __global const int2 *face_edges,
                                __global const float4 *edge_planes) {
  if (q->kind == BVH_QUERY_SEGMENT) {
    return polygon_hit(p, q->origin, q->direction, q->t_lo, q->t_hi, polygon_faces, face_planes,
                       face_edges, edge_planes);
  }
  for (int f = polygon_faces[p]; f < polygon_faces[p + 1]; ++f) {
    float4 plane = face_planes[f];
    int above = 0, below = 0;
    for (int k = 0; k < q->point_count; ++k) {
      float height = dot(plane.xyz, q->points[k]) - plane.w;
      above += height > q->margin;
      below += height < -q->margin;
    }
    if (above < q->point_count && below < q->point_count) return true;
  }
  return false;
}

// Whether a polygon other than skip_a and skip_b is one the query looks for: the BVH walked
// depth first, as PolygonBvh walks it.
inline bool bvh_any_polygon(const BvhQuery *q, int skip_a, int skip_b, PARAMS_OF(BVH_ARGS)) {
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
    if (!query_meets_box(q, bvh_vectors[2 * index], bvh_vectors[2 * index + 1])) continue;
    int2 links = node_links[index];
    if (links.y == 0) {
      stack[depth++] = links.x;
      stack[depth++] = index + 1;
      continue;
    }
    for (int i = links.x; i < links.x + links.y; ++i) {
      int p = primitive_order[i];
      if (p == skip_a || p == skip_b) continue;
      if (query_meets_polygon(q, p, polygon_faces, face_planes, face_edges, edge_planes)) {
        return true;
      }
    }
  }
  return false;
}

// PolygonBvh::occluded on the device.
inline bool segment_occluded(float3 a, float3 b, int skip_a, int skip_b,
                             PARAMS_OF(BVH_ARGS)) {
  BvhQuery q;
  q.kind = BVH_QUERY_SEGMENT;
  q.origin = a;
  q.direction = b - a;
  q.t_lo = SEGMENT_END_MARGIN;
  q.t_hi = 1.0f - SEGMENT_END_MARGIN;
  return bvh_any_polygon(&q, skip_a, skip_b, NAMES_OF(BVH_ARGS));
}

// Two elements as the rays between them see them: side 0 the lower id.
typedef struct {
  int low, high;
  ff_vec3 low_corners[4], high_corners[4];
  int low_count, high_count;
} ElementPair;

inline ElementPair element_pair(int a, int b, __global const float4 *corners,
                                __global const int *corner_counts) {
  ElementPair pair;
  pair.low = min(a, b);
  pair.high = max(a, b);
  load_corners(corners, pair.low, pair.low_corners);
  load_corners(corners, pair.high, pair.high_corners);
  pair.low_count = corner_counts[pair.low];
  pair.high_count = corner_counts[pair.high];
  return pair;
}

// Segment k of `rays` between stratified points of the pair's sides, drawn from `seed`.
inline void pair_segment(const ElementPair *pair, vs_u64 seed, int k, int rays, float3 *from,
                         float3 *to) {
  float u_low, v_low, u_high, v_high;
  vs_sample_uv(seed, 0, (vs_u32)k, (vs_u32)rays, &u_low, &v_low);
  vs_sample_uv(seed, 1, (vs_u32)k, (vs_u32)rays, &u_high, &v_high);
  *from = ff_point_on(pair->low_corners, pair->low_count, u_low, v_low);
  *to = ff_point_on(pair->high_corners, pair->high_count, u_high, v_high);
}

// ElementVisibility::between on the device: the unblocked fraction of `rays` sample pairs.
inline float element_visibility(int a, int b, int rays, PARAMS_OF(MESH_ARGS),
                               PARAMS_OF(BVH_ARGS)) {
  const ElementPair pair = element_pair(a, b, corners, corner_counts);
  vs_u64 seed = vs_pair_seed((vs_u32)a, (vs_u32)b);
  int unblocked = 0;
  for (int k = 0; k < rays; ++k) {
    float3 from, to;
    pair_segment(&pair, seed, k, rays, &from, &to);
    unblocked += !segment_occluded(from, to, surfaces[pair.low], surfaces[pair.high],
                                   NAMES_OF(BVH_ARGS));
  }
  return (float)unblocked / (float)rays;
}

// F_receiver,sender V (full_matrix_form_factor times visibility) on the device; rays 0: no test.
inline float element_coupling(int receiver, int sender, int kind, int receiver_samples, int rays,
                              PARAMS_OF(COUPLING_ARGS)) {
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
