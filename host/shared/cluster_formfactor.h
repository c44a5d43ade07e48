// The form factor from a point to a cluster of polygons far from it, written once in the common
// subset of C++ and OpenCL C (formfactor.h, which the includer has, provides ff_real and ff_vec3).
//
// Seen from afar, a cluster's polygons j (areas A_j, unit normals n_j) show the point x the
// projected area P(w) = sum_j A_j max(0, n_j . w), w the unit direction from the cluster to x,
// and F = cos_r P(w) / (pi d^2) (the point formula of every member with one distance and one
// direction). Taken at the centroid alone, that misses how the kernel bends across the cluster
// (a flat patch at two radii: 2-5% too little, always too little); taken at six points that
// keep the cluster's area-weighted mean and covariance, c +- sqrt(3) times each principal
// half-axis, a sixth of P each (the third-degree spherical-radial cubature), the error falls to
// the fourth order. P is the clamped-cosine convolution of the cluster's normals weighted by area,
// so its spherical harmonics up to order 2 give it to a few percent (Ramamoorthi and Hanrahan 2001,
// "An efficient representation for irradiance environment maps": A_0 = pi, A_1 = 2 pi / 3,
// A_2 = pi / 4). Where a normal cone holding every n_j says that all members face w, or none
// does, P is exact: the area vector's projection, or 0 (a flat wall seen from behind gets no
// light through the harmonics' ringing). Elsewhere the harmonics are held between the bounds
// max(0, N . w) <= P(w) <= sum_a |w_a| (the area facing along axis a's sign of w_a).
#ifndef RADIOSITY_CLUSTER_FORMFACTOR_H
#define RADIOSITY_CLUSTER_FORMFACTOR_H

#include "shared/formfactor.h"

#ifndef __OPENCL_VERSION__
namespace radiosity {
using std::fabs;
#endif

#define CL_HARMONICS 9

// What a cluster's far field needs, summed over its polygons (sums of children add up).
typedef struct ClusterShape {
  ff_vec3 centroid;  // the area-weighted mean of the members' points
  // sqrt(3) times the principal half-axes of the members' points (the eigenvectors of their
  // area-weighted covariance, each times the square root of its eigenvalue)
  ff_vec3 spread[3];
  ff_real radius;  // of a sphere about the centroid holding every member's corners
  ff_real area;
  ff_vec3 area_vector;  // N = sum A_j n_j
  ff_vec3 cone_axis;    // every n_j within the cone's half-angle of its axis
  ff_real cone_cos, cone_sin;
  ff_real axis_area[6];             // sum A_j max(0, n_j . e) for e = +x, -x, +y, -y, +z, -z
  ff_real harmonics[CL_HARMONICS];  // sum A_j Y_lm(n_j), l <= 2, real harmonics
} ClusterShape;

// The real spherical harmonics Y_lm up to l = 2 at unit vector n (l = 0; l = 1: m = -1, 0, 1;
// l = 2: m = -2 .. 2).
FF_FN void cl_harmonics_at(ff_vec3 n, ff_real* y) {
  y[0] = (ff_real)0.282094791773878;
  y[1] = (ff_real)0.488602511902920 * n.y;
  y[2] = (ff_real)0.488602511902920 * n.z;
  y[3] = (ff_real)0.488602511902920 * n.x;
  y[4] = (ff_real)1.092548430592079 * n.x * n.y;
  y[5] = (ff_real)1.092548430592079 * n.y * n.z;
  y[6] = (ff_real)0.315391565252520 * ((ff_real)3 * n.z * n.z - (ff_real)1);
  y[7] = (ff_real)1.092548430592079 * n.x * n.z;
  y[8] = (ff_real)0.546274215296040 * (n.x * n.x - n.y * n.y);
}

// P(w) of the cluster: sum_j A_j max(0, n_j . w), for unit w.
FF_FN ff_real cl_projected_area(const ClusterShape* shape, ff_vec3 w) {
  ff_real facing = dot(shape->area_vector, w);
  if (shape->cone_cos > (ff_real)0) {
    ff_real along_axis = dot(shape->cone_axis, w);
    if (along_axis >= shape->cone_sin) return fmax(facing, (ff_real)0);
    if (along_axis <= -shape->cone_sin) return (ff_real)0;
  }
  ff_real y[CL_HARMONICS];
  cl_harmonics_at(w, y);
  ff_real band[3] = {FF_PI, (ff_real)2 * FF_PI / (ff_real)3, FF_PI / (ff_real)4};
  ff_real p = (ff_real)0;
  for (int k = 0; k < CL_HARMONICS; ++k) {
    p += band[k == 0 ? 0 : (k < 4 ? 1 : 2)] * shape->harmonics[k] * y[k];
  }
  ff_real upper = fabs(w.x) * shape->axis_area[w.x >= (ff_real)0 ? 0 : 1] +
                  fabs(w.y) * shape->axis_area[w.y >= (ff_real)0 ? 2 : 3] +
                  fabs(w.z) * shape->axis_area[w.z >= (ff_real)0 ? 4 : 5];
  return fmin(fmax(p, fmax(facing, (ff_real)0)), fmin(upper, shape->area));
}

// F from the point x (unit normal n) to the part of the cluster at `point`: cos_r P(-w) / (pi d^2),
// w the unit direction from x to `point`.
FF_FN ff_real cl_point_kernel(ff_vec3 x, ff_vec3 n, ff_vec3 point, const ClusterShape* shape) {
  ff_vec3 d = point - x;
  ff_real d2 = dot(d, d);
  if (!(d2 > (ff_real)0)) return (ff_real)0;
  ff_vec3 w = d / sqrt(d2);
  ff_real cos_r = dot(n, w);
  if (cos_r <= (ff_real)0) return (ff_real)0;
  return cos_r * cl_projected_area(shape, -w) / (FF_PI * d2);
}

// F from the point x (unit normal n) to the cluster: the kernel at the six points, at most 1.
FF_FN ff_real cl_point_to_cluster(ff_vec3 x, ff_vec3 n, const ClusterShape* shape) {
  ff_real sum = (ff_real)0;
  for (int k = 0; k < 3; ++k) {
    sum += cl_point_kernel(x, n, shape->centroid + shape->spread[k], shape) +
           cl_point_kernel(x, n, shape->centroid - shape->spread[k], shape);
  }
  return ff_clamp_unit(sum / (ff_real)6);
}

// Point j (0 to 5) of the cluster's six-point cubature: the centroid plus or minus a spread.
FF_FN ff_vec3 cl_cubature_point(const ClusterShape* shape, int j) {
  ff_vec3 spread = shape->spread[j / 2];
  return j % 2 == 0 ? shape->centroid + spread : shape->centroid - spread;
}

// The vector form factor from a cluster to another far from it: G such that a point of the
// receiving cluster with unit normal n facing the sender gets F = n . G, the point formula
// without its receiver cosine (cl_point_kernel: cos_r P(-w) / (pi d^2), cos_r = n . w), so that
// the receiving members' F add up over the members as their area vectors do. Averaged over the
// six points of each cluster (cl_point_to_cluster's cubature), at both ends.
FF_FN ff_vec3 cl_cluster_to_cluster(const ClusterShape* receiver, const ClusterShape* sender) {
  ff_vec3 sum = receiver->centroid * (ff_real)0;
  for (int j = 0; j < 6; ++j) {
    ff_vec3 x = cl_cubature_point(receiver, j);
    for (int k = 0; k < 6; ++k) {
      ff_vec3 d = cl_cubature_point(sender, k) - x;
      ff_real d2 = dot(d, d);
      if (!(d2 > (ff_real)0)) continue;
      ff_vec3 w = d / sqrt(d2);
      sum += w * (cl_projected_area(sender, -w) / (FF_PI * d2));
    }
  }
  return sum / (ff_real)36;
}

// Whether a receiver within `receiver_radius` of `receiver_centroid` sees the cluster from afar:
// its nearest point more than `separation` cluster radii from the cluster's centroid, so that the
// members' distances and directions stay within about 1 / separation of the centroid's.
// CL_LINK_SEPARATION for links; CL_SCENE_SEPARATION, farther, for a leaf's scene form factor,
// which the links are normalized to (hr_link_normalization), so that the far field's residual
// error (+0.13% of F in a closed cube of triangles at 2 radii, times 1 / (1 - rho) in B) comes
// into the rows' sums only at the farther distance.
#define CL_LINK_SEPARATION ((ff_real)2)
#define CL_SCENE_SEPARATION ((ff_real)4)

FF_FN int cl_far(ff_vec3 receiver_centroid, ff_real receiver_radius, const ClusterShape* shape,
                 ff_real separation) {
  return length(shape->centroid - receiver_centroid) - receiver_radius > separation * shape->radius;
}

// Whether the whole cluster lies behind the plane through `receiver_centroid` with unit normal
// `receiver_normal`: no member then faces any point of a flat receiver in that plane, so it sends
// the receiver nothing (F = 0) and the cluster need not be looked into.
FF_FN int cl_behind(ff_vec3 receiver_centroid, ff_vec3 receiver_normal, const ClusterShape* shape) {
  return dot(receiver_normal, shape->centroid - receiver_centroid) < -shape->radius;
}

#ifndef __OPENCL_VERSION__
}  // namespace radiosity
#endif

#endif  // RADIOSITY_CLUSTER_FORMFACTOR_H
