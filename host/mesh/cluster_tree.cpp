// ClusterTree: a bounding-volume hierarchy of clusters above a hierarchy's root polygons.
#include "mesh/cluster_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "util/numbers.h"
#include <vector>


namespace radiosity {

namespace {

// The area-weighted second moment about `centre` of the triangle a b c, uniform over its area:
// A ((g - centre)(g - centre)^T + the triangle's covariance, sum_i (v_i - g)(v_i - g)^T / 12).
glm::dmat3 triangle_moment(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 centre) {
  const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
  const glm::dvec3 g = (a + b + c) / 3.0;
  glm::dmat3 moment = glm::outerProduct(g - centre, g - centre);
  for (const glm::dvec3& v : {a, b, c}) moment += glm::outerProduct(v - g, v - g) / 12.0;
  return area * moment;
}

// The eigenvectors (columns of *vectors) and eigenvalues of a symmetric 3 x 3 matrix, by cyclic
// Jacobi rotations (Golub and Van Loan, section 8.5).
glm::dvec3 symmetric_eigen(glm::dmat3 m, glm::dmat3* vectors) {
  glm::dmat3 v(1.0);
  for (int sweep = 0; sweep < 32; ++sweep) {
    const double off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    if (off <= 1e-30 * (m[0][0] * m[0][0] + m[1][1] * m[1][1] + m[2][2] * m[2][2]) || off == 0.0) {
      break;
    }
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (m[p][q] == 0.0) continue;
        const double theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
        const double t = (theta >= 0.0 ? 1.0 : -1.0) /
                         (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        glm::dmat3 rotation(1.0);
        rotation[p][p] = c;
        rotation[q][q] = c;
        rotation[q][p] = s;   // column q, row p
        rotation[p][q] = -s;  // column p, row q
        m = glm::transpose(rotation) * m * rotation;
        v = v * rotation;
      }
    }
  }
  *vectors = v;
  return glm::dvec3(m[0][0], m[1][1], m[2][2]);
}

}  // namespace

ClusterShape cluster_shape(const Hierarchy& h, const int* roots, int count) {
  ClusterShape shape{};
  glm::dvec3 weighted_centroid(0.0);
  for (int i = 0; i < count; ++i) {
    const int r = roots[i];
    const double a = h.area[r];
    const glm::dvec3 n = h.normal[r];
    shape.area += a;
    weighted_centroid += a * h.centroid[r];
    shape.area_vector += a * n;
    const double along[6] = {n.x, -n.x, n.y, -n.y, n.z, -n.z};
    for (int k = 0; k < 6; ++k) shape.axis_area[k] += a * std::max(along[k], 0.0);
    double y[CL_HARMONICS];
    cl_harmonics_at(n, y);
    for (int k = 0; k < CL_HARMONICS; ++k) shape.harmonics[k] += a * y[k];
  }
  shape.centroid = shape.area > 0.0 ? weighted_centroid / shape.area : h.centroid[roots[0]];
  const double length = glm::length(shape.area_vector);
  // A cone about the mean normal; none (cos 0) where the normals cancel out.
  shape.cone_axis = length > 0.0 ? shape.area_vector / length : glm::dvec3(0.0, 0.0, 1.0);
  double cone_cos = length > 0.0 ? 1.0 : 0.0;
  for (int i = 0; i < count; ++i) {
    const int r = roots[i];
    cone_cos = std::min(cone_cos, glm::dot(shape.cone_axis, h.normal[r]));
    for (int k = 0; k < h.corner_count[r]; ++k) {
      shape.radius = std::max(shape.radius, glm::length(h.corners[r][k] - shape.centroid));
    }
  }
  shape.cone_cos = std::max(cone_cos, 0.0);
  shape.cone_sin = std::sqrt(std::max(0.0, 1.0 - shape.cone_cos * shape.cone_cos));
  glm::dmat3 moment(0.0);
  for (int i = 0; i < count; ++i) {
    const std::array<glm::dvec3, 4>& v = h.corners[roots[i]];
    moment += triangle_moment(v[0], v[1], v[2], shape.centroid);
    if (h.corner_count[roots[i]] == 4) moment += triangle_moment(v[0], v[2], v[3], shape.centroid);
  }
  glm::dmat3 axes;
  const glm::dvec3 variance =
      symmetric_eigen(shape.area > 0.0 ? moment / shape.area : glm::dmat3(0.0), &axes);
  for (int k = 0; k < 3; ++k) shape.spread[k] = std::sqrt(3.0 * std::max(variance[k], 0.0)) * axes[k];
  return shape;
}

double node_radius(const Hierarchy& h, int node) {
  double radius = 0.0;
  for (int k = 0; k < h.corner_count[node]; ++k) {
    radius = std::max(radius, glm::length(h.corners[node][k] - h.centroid[node]));
  }
  return radius;
}

double node_to_cluster_form_factor(const Hierarchy& h, int node, const ClusterShape& shape, int n) {
  if (n <= 1) return cl_point_to_cluster(h.centroid[node], h.normal[node], &shape);
  double sum = 0.0;
  for (int k = 0; k < n * n; ++k) {
    const glm::dvec3 x = ff_receiver_sample(h.corners[node].data(), h.corner_count[node], n, k);
    sum += cl_point_to_cluster(x, h.normal[node], &shape);
  }
  return sum / (n * n);
}

namespace {

// The direction among +x, -x, +y, -y, +z, -z (0 to 5) nearest to unit vector n.
int facing_class(const glm::dvec3& n) {
  const glm::dvec3 a = glm::abs(n);
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  return 2 * axis + (n[axis] < 0.0 ? 1 : 0);
}

class TreeBuilder {
 public:
  TreeBuilder(const Hierarchy& h, ClusterTree& tree) : h_(h), tree_(tree) {}

  // The tree over members[class_start[first] .. class_start[last]): the classes halved as
  // lists, each class's roots then in space.
  void build_classes(const std::vector<int>& class_start, int first, int last) {
    if (last - first == 1) {
      build(class_start[first], class_start[last]);
      return;
    }
    const int cluster = append(class_start[first], class_start[last]);
    const int middle = first + (last - first) / 2;
    build_classes(class_start, first, middle);
    tree_.second_child[cluster] = static_cast<int>(tree_.shape.size());
    build_classes(class_start, middle, last);
  }

  // Appends the cluster of members[begin, end) and, depth first, its children.
  void build(int begin, int end) {
    const int cluster = append(begin, end);
    if (end - begin <= kClusterLeafRoots) return;
    const int middle = begin + (end - begin) / 2;
    halve(begin, end);
    build(begin, middle);
    tree_.second_child[cluster] = static_cast<int>(tree_.shape.size());
    build(middle, end);
  }

 private:
  // Appends the cluster of members[begin, end), as yet without children.
  int append(int begin, int end) {
    const int cluster = static_cast<int>(tree_.shape.size());
    tree_.shape.push_back(cluster_shape(h_, tree_.members.data() + begin, end - begin));
    tree_.second_child.push_back(-1);
    tree_.first_member.push_back(begin);
    tree_.member_count.push_back(end - begin);
    return cluster;
  }

  // Orders members[begin, end) about their median along the longest axis of their centroids'
  // bounds.
  void halve(int begin, int end) {
    glm::dvec3 lower(h_.centroid[tree_.members[begin]]), upper(lower);
    for (int i = begin; i < end; ++i) {
      lower = glm::min(lower, h_.centroid[tree_.members[i]]);
      upper = glm::max(upper, h_.centroid[tree_.members[i]]);
    }
    const glm::dvec3 extent = upper - lower;
    const int axis =
        extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    // Ties broken by root id, so the tree does not depend on the library's selection order.
    std::nth_element(tree_.members.begin() + begin, tree_.members.begin() + (begin + end) / 2,
                     tree_.members.begin() + end, [&](int a, int b) {
                       const double ka = h_.centroid[a][axis], kb = h_.centroid[b][axis];
                       return ka < kb || (ka == kb && a < b);
                     });
  }

  const Hierarchy& h_;
  ClusterTree& tree_;
};

}  // namespace

ClusterTree::ClusterTree(const Hierarchy& h) {
  // First apart by whether the roots emit and by the axis direction they face, then in space.
  // A link sees a cluster's B as uniform over it: where bright emitters and the dark surfaces
  // beside them share a cluster, what blocks the one and not the other is lost (a lamp just
  // below a ceiling hides the ceiling, not itself: a room of triangles came out 1.7% too dark).
  // And a cluster that faces several ways is seen from afar as though each of its parts had the
  // mean orientation (a cube's corner as one cluster sent 13% too little light); one that faces
  // one way nearly as it is (a flat one exactly, cl_projected_area). Rooms and furniture face
  // the axes.
  std::vector<std::vector<int>> by_class(12);
  for (int r = 0; r < h.root_count; ++r) {
    const bool emits = channel_sum(h.emission[r]) > 0.0;
    by_class[facing_class(h.normal[r]) + (emits ? 6 : 0)].push_back(r);
  }
  std::vector<int> class_start{0};
  for (const std::vector<int>& roots : by_class) {
    if (roots.empty()) continue;
    members.insert(members.end(), roots.begin(), roots.end());
    class_start.push_back(static_cast<int>(members.size()));
  }
  if (h.root_count > 0) {
    TreeBuilder(h, *this).build_classes(class_start, 0, static_cast<int>(class_start.size()) - 1);
  }
  area_before.assign(members.size() + 1, 0.0);
  for (size_t i = 0; i < members.size(); ++i) area_before[i + 1] = area_before[i] + h.area[members[i]];
}

}  // namespace radiosity
