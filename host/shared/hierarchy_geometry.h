// Quadtree node geometry (children, area, centroid), written once in the common subset of C++
// and OpenCL C.
//
// A node is a planar triangle or quad, corners counter-clockwise about its normal. Splitting cuts
// it at its edge midpoints (and, for a quad, its bilinear centre) into four children of its own
// shape that tile it exactly, so children stay in the parent's plane and their areas add up to
// the parent's. The CPU hierarchy (mesh/hierarchy.cpp) and a kernel that writes children
// evaluate the same expressions. The including code provides ff_real, ff_vec3 and FF_FN
// (formfactor.h, which kernels receive first).
#ifndef RADIOSITY_HIERARCHY_GEOMETRY_H
#define RADIOSITY_HIERARCHY_GEOMETRY_H

#include "shared/formfactor.h"

#ifndef __OPENCL_VERSION__
namespace radiosity {
#endif

#define HR_CHILD_COUNT 4

FF_FN ff_vec3 hr_midpoint(ff_vec3 a, ff_vec3 b) { return (a + b) * (ff_real)0.5; }

// The corners of child `child` (0 to 3) of a triangle or quad node, written to out[0..count).
// Child k < corner_count keeps corner k (followed by the midpoints of the edges leaving and
// entering it, with a quad's centre between them); a triangle's child 3 is the middle triangle
// of the three edge midpoints. All keep the parent's orientation.
FF_FN void hr_child_corners(const ff_vec3* corners, int corner_count, int child, ff_vec3* out) {
  if (corner_count == 3 && child == 3) {
    out[0] = hr_midpoint(corners[0], corners[1]);
    out[1] = hr_midpoint(corners[1], corners[2]);
    out[2] = hr_midpoint(corners[2], corners[0]);
    return;
  }
  ff_vec3 corner = corners[child];
  ff_vec3 next = corners[(child + 1) % corner_count];
  ff_vec3 previous = corners[(child + corner_count - 1) % corner_count];
  out[0] = corner;
  out[1] = hr_midpoint(corner, next);
  if (corner_count == 4) {
    out[2] = ff_point_on(corners, 4, (ff_real)0.5, (ff_real)0.5);
    out[3] = hr_midpoint(previous, corner);
  } else {
    out[2] = hr_midpoint(previous, corner);
  }
}

// Area of a planar triangle or quad (a quad's is half the cross product of its diagonals).
FF_FN ff_real hr_area(const ff_vec3* corners, int corner_count) {
  if (corner_count == 4) {
    return length(cross(corners[2] - corners[0], corners[3] - corners[1])) * (ff_real)0.5;
  }
  return length(cross(corners[1] - corners[0], corners[2] - corners[0])) * (ff_real)0.5;
}

// Centroid of a planar triangle or quad: a quad's is the area-weighted mean of the centroids of
// its two triangles on the diagonal from corner 0 (the corner mean for a degenerate one).
FF_FN ff_vec3 hr_centroid(const ff_vec3* corners, int corner_count) {
  ff_real third = (ff_real)1 / (ff_real)3;
  if (corner_count == 3) return (corners[0] + corners[1] + corners[2]) * third;
  ff_real first = length(cross(corners[1] - corners[0], corners[2] - corners[0]));
  ff_real second = length(cross(corners[2] - corners[0], corners[3] - corners[0]));
  if (first + second <= (ff_real)0) {
    return (corners[0] + corners[1] + corners[2] + corners[3]) * (ff_real)0.25;
  }
  return ((corners[0] + corners[1] + corners[2]) * first +
          (corners[0] + corners[2] + corners[3]) * second) *
         (third / (first + second));
}

#ifndef __OPENCL_VERSION__
}  // namespace radiosity
#endif

#endif  // RADIOSITY_HIERARCHY_GEOMETRY_H
