// Form-factor formulas, written once in the common subset of C++ and OpenCL C.
//
// The CPU reference includes this header and gets double precision with glm vectors; an OpenCL
// kernel includes the same text and gets float (or double with -DFF_USE_DOUBLE), so the two
// backends evaluate the same expressions. Every function gives the form factor from a
// differential receiver dA_r at point x_r (unit normal n_r) to a sender of area A_s: the fraction
// of the energy leaving dA_r that reaches the sender, the F_rs of B_r = E_r + rho_r sum F_rs B_s.
#ifndef RADIOSITY_FORMFACTOR_H
#define RADIOSITY_FORMFACTOR_H

#ifdef __OPENCL_VERSION__
#ifdef FF_USE_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double ff_real;
typedef double3 ff_vec3;
#else
typedef float ff_real;
typedef float3 ff_vec3;
#endif
#define FF_FN inline
#else
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
namespace radiosity {
typedef double ff_real;
typedef glm::dvec3 ff_vec3;
using glm::cross;
using glm::dot;
using glm::length;
using std::atan2;
using std::fmax;
using std::fmin;
using std::sqrt;
#define FF_FN inline
#endif

// The relative rounding of ff_real: the coordinates of meshed corners carry about this much of
// their magnitude.
#if defined(__OPENCL_VERSION__) && !defined(FF_USE_DOUBLE)
#define FF_REAL_EPSILON ((ff_real)FLT_EPSILON)
#else
#define FF_REAL_EPSILON ((ff_real)2.220446049250313e-16)
#endif

#define FF_PI ((ff_real)3.14159265358979323846)
// Senders are triangles or quads; clipping at the receiver's horizon adds at most one corner.
#define FF_MAX_POLYGON_CORNERS 8
#define FF_MAX_CLIPPED_CORNERS (FF_MAX_POLYGON_CORNERS + 1)

// The point at (u, v) in [0,1]^2 on a triangle or quad element: bilinear on quads; on
// triangles the square is folded along its diagonal, so uniform (u, v) gives uniform points.
FF_FN ff_vec3 ff_point_on(const ff_vec3* corners, int corner_count, ff_real u, ff_real v) {
  if (corner_count == 4) {
    return corners[0] * ((1 - u) * (1 - v)) + corners[1] * (u * (1 - v)) + corners[2] * (u * v) +
           corners[3] * ((1 - u) * v);
  }
  if (u + v > (ff_real)1) {
    u = 1 - u;
    v = 1 - v;
  }
  return corners[0] + (corners[1] - corners[0]) * u + (corners[2] - corners[0]) * v;
}

FF_FN ff_real ff_clamp_unit(ff_real f) { return fmin(fmax(f, (ff_real)0), (ff_real)1); }

// r^2 cos_r cos_s between x_r and x_s and the squared distance r^2 in *r2; 0 when either
// faces away from the other.
FF_FN ff_real ff_cosines_times_r2(ff_vec3 x_r, ff_vec3 n_r, ff_vec3 x_s, ff_vec3 n_s, ff_real* r2) {
  ff_vec3 d = x_s - x_r;
  *r2 = dot(d, d);
  ff_real cos_r_times_r = dot(n_r, d);
  ff_real cos_s_times_r = -dot(n_s, d);
  if (*r2 <= (ff_real)0 || cos_r_times_r <= (ff_real)0 || cos_s_times_r <= (ff_real)0) {
    return (ff_real)0;
  }
  return cos_r_times_r * cos_s_times_r;
}

// Point to point (thesis eq. 2.30): cos_r cos_s A_s / (pi r^2). Cheap; unbounded as r -> 0, so
// it is clamped to 1 and is poor for neighbours that share an edge.
FF_FN ff_real ff_point(ff_vec3 x_r, ff_vec3 n_r, ff_vec3 x_s, ff_vec3 n_s, ff_real area_s) {
  ff_real r2;
  ff_real cosines = ff_cosines_times_r2(x_r, n_r, x_s, n_s, &r2);
  return cosines > (ff_real)0 ? ff_clamp_unit(cosines * area_s / (FF_PI * r2 * r2)) : (ff_real)0;
}

// Disk approximation (Wallace, Elmquist and Haines 1989): the sender as a disk of area A_s
// facing the receiver, cos_r cos_s A_s / (pi r^2 + A_s). Bounded for close pairs.
FF_FN ff_real ff_disk(ff_vec3 x_r, ff_vec3 n_r, ff_vec3 x_s, ff_vec3 n_s, ff_real area_s) {
  ff_real r2;
  ff_real cosines = ff_cosines_times_r2(x_r, n_r, x_s, n_s, &r2);
  return cosines > (ff_real)0 ? ff_clamp_unit(cosines * area_s / (r2 * (FF_PI * r2 + area_s)))
                              : (ff_real)0;
}

// Analytic point to polygon (Lambert's contour integral; thesis eq. 2.23-2.26): with
// r_k = corner_k - x_r, F = -1/(2 pi) sum_k gamma_k n_r . (r_k x r_k+1) / |r_k x r_k+1|, where
// gamma_k, the angle between r_k and r_k+1, is taken with atan2 (exact near 0 and pi, unlike
// acos). The polygon is first clipped to the receiver's upper half-space, so parts below the
// horizon do not count. The corners are counter-clockwise about the sender normal n_s; a sender
// that faces away from x_r gives 0. Exact for an unoccluded sender. At most
// FF_MAX_POLYGON_CORNERS corners: more give NaN, never a silently wrong number.
FF_FN ff_real ff_polygon(ff_vec3 x_r, ff_vec3 n_r, const ff_vec3* corners, int corner_count,
                         ff_vec3 n_s) {
  if (corner_count > FF_MAX_POLYGON_CORNERS) return (ff_real)NAN;
  if (dot(n_s, x_r - corners[0]) <= (ff_real)0) return (ff_real)0;
  ff_vec3 clipped[FF_MAX_CLIPPED_CORNERS];
  int clipped_count = 0;
  for (int k = 0; k < corner_count; ++k) {
    ff_vec3 a = corners[k] - x_r;
    ff_vec3 b = corners[(k + 1) % corner_count] - x_r;
    ff_real height_a = dot(n_r, a);
    ff_real height_b = dot(n_r, b);
    if (height_a > (ff_real)0) clipped[clipped_count++] = a;
    if ((height_a > (ff_real)0) != (height_b > (ff_real)0)) {
      ff_real t = height_a / (height_a - height_b);
      clipped[clipped_count++] = a + (b - a) * t;
    }
  }
  ff_real sum = (ff_real)0;
  for (int k = 0; k < clipped_count; ++k) {
    ff_vec3 a = clipped[k];
    ff_vec3 b = clipped[(k + 1) % clipped_count];
    ff_vec3 normal = cross(a, b);
    ff_real sine_times = length(normal);
    if (sine_times > (ff_real)0) {
      sum += atan2(sine_times, dot(a, b)) * dot(n_r, normal) / sine_times;
    }
  }
  return ff_clamp_unit(-sum / ((ff_real)2 * FF_PI));
}

// Form-factor kinds, as FormFactorKind numbers them.
#define FF_KIND_POINT 0
#define FF_KIND_DISK 1
#define FF_KIND_ANALYTIC 2

// Sample k of the n x n receiver samples: centroids of the uniform subdivision, n^2 equal
// sub-quads of a quad (row-major), or the n^2 equal sub-triangles of a triangle (row i of the
// lattice holds n - i upright and n - i - 1 inverted ones, alternating).
FF_FN ff_vec3 ff_receiver_sample(const ff_vec3* corners, int corner_count, int n, int k) {
  if (corner_count == 4) {
    return ff_point_on(corners, 4, ((ff_real)(k / n) + (ff_real)0.5) / (ff_real)n,
                       ((ff_real)(k % n) + (ff_real)0.5) / (ff_real)n);
  }
  int row = 0;
  while (k >= 2 * (n - row) - 1) {
    k -= 2 * (n - row) - 1;
    ++row;
  }
  ff_real third = (ff_real)1 / (ff_real)3;
  ff_real i = (ff_real)row + ((k % 2 == 0) ? third : 2 * third);
  ff_real j = (ff_real)(k / 2) + ((k % 2 == 0) ? third : 2 * third);
  return corners[0] + (corners[1] - corners[0]) * (i / (ff_real)n) +
         (corners[2] - corners[0]) * (j / (ff_real)n);
}

// F from a point of the receiver to the sender element by the chosen kind.
FF_FN ff_real ff_point_to_element(ff_vec3 x_r, ff_vec3 n_r, const ff_vec3* sender_corners,
                                  int sender_count, ff_vec3 sender_normal, ff_vec3 sender_centroid,
                                  ff_real sender_area, int kind) {
  if (kind == FF_KIND_POINT) {
    return ff_point(x_r, n_r, sender_centroid, sender_normal, sender_area);
  }
  if (kind == FF_KIND_DISK) {
    return ff_disk(x_r, n_r, sender_centroid, sender_normal, sender_area);
  }
  return ff_polygon(x_r, n_r, sender_corners, sender_count, sender_normal);
}

// A corner closer to the other element's plane than this fraction of the larger element's size
// lies on that plane. Back-to-back and coplanar faces (a two-sided lamp, a shelf, a fin) share
// corners that meshing rounds by an ulp to either side, and a sender a rounding in front of a
// receiver's plane covers its whole hemisphere: F near 1 where it is 0.
#define FF_PLANE_TOLERANCE ((ff_real)1e-9)

// The tolerance of the plane tests between two elements: FF_PLANE_TOLERANCE of the larger one's
// size (the sender's side, the receiver's largest corner distance from its centroid), and the
// rounding of their coordinates (a float device holds positions to about 6e-8 of their
// magnitude; the solver hands it coordinates about the scene's centre). Not more: a plate 1e-6
// above a floor is 17 float roundings of a coordinate of 0.5 away from it.
FF_FN ff_real ff_plane_tolerance(const ff_vec3* receiver_corners, int receiver_count,
                                 ff_vec3 receiver_centroid, ff_vec3 sender_centroid,
                                 ff_real sender_area) {
  ff_real size = sqrt(sender_area);
  for (int k = 0; k < receiver_count; ++k) {
    size = fmax(size, length(receiver_corners[k] - receiver_centroid));
  }
  return FF_PLANE_TOLERANCE * size +
         (ff_real)2 * FF_REAL_EPSILON * (length(receiver_centroid) + length(sender_centroid));
}

// Whether the two elements may see each other: some corner of the sender above the receiver's
// plane and some corner of the receiver in front of the sender's, beyond ff_plane_tolerance.
FF_FN int ff_may_face(const ff_vec3* receiver_corners, int receiver_count, ff_vec3 receiver_normal,
                      ff_vec3 receiver_centroid, const ff_vec3* sender_corners, int sender_count,
                      ff_vec3 sender_normal, ff_vec3 sender_centroid, ff_real sender_area) {
  ff_real tolerance = ff_plane_tolerance(receiver_corners, receiver_count, receiver_centroid,
                                         sender_centroid, sender_area);
  int sender_above = 0;
  int receiver_in_front = 0;
  for (int k = 0; k < sender_count; ++k) {
    sender_above |= dot(receiver_normal, sender_corners[k] - receiver_centroid) > tolerance;
  }
  for (int k = 0; k < receiver_count; ++k) {
    receiver_in_front |= dot(sender_normal, receiver_corners[k] - sender_centroid) > tolerance;
  }
  return sender_above && receiver_in_front;
}

// F from receiver element to sender element, averaged over n x n receiver samples (n = 1: the
// centroid). Elements that cannot see each other (the sender wholly below the receiver's
// plane, or the receiver wholly behind the sender's, up to ff_plane_tolerance) give 0 before
// any sampling.
FF_FN ff_real ff_element_to_element(const ff_vec3* receiver_corners, int receiver_count,
                                    ff_vec3 receiver_normal, ff_vec3 receiver_centroid,
                                    const ff_vec3* sender_corners, int sender_count,
                                    ff_vec3 sender_normal, ff_vec3 sender_centroid,
                                    ff_real sender_area, int kind, int n) {
  if (!ff_may_face(receiver_corners, receiver_count, receiver_normal, receiver_centroid,
                   sender_corners, sender_count, sender_normal, sender_centroid, sender_area)) {
    return (ff_real)0;
  }
  if (n <= 1) {
    return ff_point_to_element(receiver_centroid, receiver_normal, sender_corners, sender_count,
                               sender_normal, sender_centroid, sender_area, kind);
  }
  ff_real sum = (ff_real)0;
  for (int k = 0; k < n * n; ++k) {
    ff_vec3 x = ff_receiver_sample(receiver_corners, receiver_count, n, k);
    sum += ff_point_to_element(x, receiver_normal, sender_corners, sender_count, sender_normal,
                               sender_centroid, sender_area, kind);
  }
  return sum / (ff_real)(n * n);
}

#ifndef __OPENCL_VERSION__
}  // namespace radiosity
#endif

#endif  // RADIOSITY_FORMFACTOR_H
