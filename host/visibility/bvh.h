// PolygonBvh: a bounding-volume hierarchy over the input polygons for ray casting.
#pragma once

#include <glm/vec3.hpp>
#include <optional>
#include <vector>

#include "scene/scene.h"

namespace radiosity {

// Flat, depth-first layout (left child follows its parent) so it can be uploaded as is.
struct BvhNode {
  glm::dvec3 lower{0.0};
  glm::dvec3 upper{0.0};
  int first = 0;  // leaf: first entry of primitive_order; interior: index of the right child
  int count = 0;  // leaf: number of polygons; interior: 0
};

class PolygonBvh {
 public:
  explicit PolygonBvh(const std::vector<Polygon>& polygons);

  // True when the segment from a to b, less a relative margin at both ends, crosses a polygon
  // other than skip_a and skip_b (the polygons the end points lie on; -1 skips none).
  bool occluded(const glm::dvec3& a, const glm::dvec3& b, int skip_a, int skip_b) const {
    return blocker(a, b, skip_a, skip_b, -1) >= 0;
  }
  // The same test, naming a polygon the segment crosses (-1: none). Polygon `hint` (-1: none;
  // skipped where it is skip_a or skip_b) is tried before the tree: the rays of one pair of
  // surfaces mostly end on the same blocker, which the caller passes on from ray to ray.
  int blocker(const glm::dvec3& a, const glm::dvec3& b, int skip_a, int skip_b, int hint) const;
  // The same test against the listed polygons only: occluded() when they hold every polygon
  // other than skip_a and skip_b that the segment can cross (a caller's culled candidates).
  // Returns the index in `polygons` of the first one crossed, -1 when none is.
  int first_blocker(const glm::dvec3& a, const glm::dvec3& b, const int* polygons,
                    int count) const;

  struct Hit {
    int polygon = -1;  // -1: nothing hit
    double t = 0.0;    // distance along the ray in units of |direction|
  };
  // The nearest polygon (other than skip) hit by origin + t * direction, t in (t_min, t_max).
  Hit closest(const glm::dvec3& origin, const glm::dvec3& direction, double t_min, double t_max,
              int skip) const;

  // A planar piece of a polygon: its plane and inward edge planes, for the point-in-polygon test.
  // A planar polygon is one face; a warped one is its fan of triangles, which meet the
  // neighbours' edges exactly where the polygon's mean plane would leave cracks.
  struct Face {
    glm::dvec3 normal;
    double offset;               // dot(normal, x) = offset on the plane
    int first_edge, edge_count;  // into edges_
  };
  struct EdgePlane {
    glm::dvec3 inward;
    double offset;  // inside when dot(inward, x) >= offset
  };
  // The flat arrays, as uploaded to a device.
  const std::vector<BvhNode>& nodes() const { return nodes_; }
  const std::vector<int>& primitive_order() const { return order_; }
  const std::vector<int>& polygon_faces() const { return first_face_; }
  const std::vector<Face>& faces() const { return faces_; }
  const std::vector<EdgePlane>& edges() const { return edges_; }

 private:
  void add_face(const std::vector<glm::dvec3>& corners, double edge_slack);
  // The least t in [t_lo, t_hi] at which origin + t * direction crosses polygon p, if any.
  std::optional<double> intersect(int p, const glm::dvec3& origin, const glm::dvec3& direction,
                                  double t_lo, double t_hi) const;
  // The node over order_[begin, end) at `depth`, and its subtree; returns its index.
  int build(int begin, int end, const std::vector<glm::dvec3>& centroids,
            const std::vector<glm::dvec3>& lowers, const std::vector<glm::dvec3>& uppers,
            int depth);
  // Reorders order_[begin, end) about the split that the surface-area heuristic prefers and
  // returns where the second part starts; `begin` when no split parts the centroids.
  int surface_area_split(int begin, int end, const glm::dvec3& centroid_lower,
                         const glm::dvec3& centroid_upper, const std::vector<glm::dvec3>& centroids,
                         const std::vector<glm::dvec3>& lowers,
                         const std::vector<glm::dvec3>& uppers);

  std::vector<Face> faces_;
  std::vector<int> first_face_;  // polygon p: faces_[first_face_[p]] to faces_[first_face_[p+1]-1]
  std::vector<EdgePlane> edges_;
  std::vector<BvhNode> nodes_;
  std::vector<int> order_;
};

}  // namespace radiosity
