// Hierarchy: the quadtrees of hierarchical radiosity, nodes in flat arrays, links per receiver.
#include "mesh/hierarchy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/polygon_geometry.h"
#include "shared/hierarchy_geometry.h"
#include "util/numbers.h"
#include "util/parallel_for.h"

namespace radiosity {
namespace {

// Subtrees per thread that leaf_mesh shares out: enough that subtrees of uneven size even out.
constexpr size_t kLeafMeshSubtreesPerThread = 16;

// A node that leaf_mesh cuts, with its corners (from its root's by the cuts of Hierarchy::split).
struct Subtree {
  int node;
  std::array<glm::dvec3, 4> corners;
};

Subtree child_of(const Subtree& parent, int child, int corner_count,
                 const std::vector<int>& first_child) {
  Subtree subtree{first_child[parent.node] + child, {}};
  hr_child_corners(parent.corners.data(), corner_count, child, subtree.corners.data());
  return subtree;
}

// An input quad longer than this many times its width becomes strips along its length, each at
// most half as long again as wide, before it roots a quadtree: a quadtree keeps its root's
// aspect to the leaves, and the oracle, which takes a node's form factors at its samples, does
// not see the near field of a long node (a 1000 x 1 x 1 corridor lit from one end: 6 leaves,
// -80% of its power).
constexpr double kMaxRootAspect = 4.0;
constexpr double kRootStripAspect = 2.0;
// At most this many strips per input quad: a sliver stays a few long roots.
constexpr int kMaxRootStrips = 1024;

// The strips of quad v (as many as its aspect asks for, 1 for most), along its longer sides.
std::vector<std::array<glm::dvec3, 4>> root_strips(const std::vector<glm::dvec3>& v) {
  const double along_u = std::max(glm::length(v[1] - v[0]), glm::length(v[2] - v[3]));
  const double along_w = std::max(glm::length(v[3] - v[0]), glm::length(v[2] - v[1]));
  const bool u_long = along_u >= along_w;
  const double ratio = u_long ? along_u / along_w : along_w / along_u;
  int strips = 1;
  if (ratio > kMaxRootAspect && std::isfinite(ratio)) {
    strips =
        static_cast<int>(std::min<double>(kMaxRootStrips, std::ceil(ratio / kRootStripAspect)));
  }
  // Bilinear in (s along v0 -> v1, t along v0 -> v3), the strips in order, each counter-clockwise
  // as the quad.
  const auto at = [&](double s, double t) {
    return v[0] * ((1 - s) * (1 - t)) + v[1] * (s * (1 - t)) + v[2] * (s * t) +
           v[3] * ((1 - s) * t);
  };
  std::vector<std::array<glm::dvec3, 4>> out;
  for (int i = 0; i < strips; ++i) {
    const double a = static_cast<double>(i) / strips, b = static_cast<double>(i + 1) / strips;
    if (strips == 1) {
      out.push_back({v[0], v[1], v[2], v[3]});
    } else if (u_long) {
      out.push_back({at(a, 0), at(b, 0), at(b, 1), at(a, 1)});
    } else {
      out.push_back({at(0, a), at(1, a), at(1, b), at(0, b)});
    }
  }
  return out;
}

}  // namespace

Hierarchy::Hierarchy(const Scene& scene) {
  for (size_t s = 0; s < scene.polygons.size(); ++s) {
    const Polygon& polygon = scene.polygons[s];
    const Material& material = scene.material_of(polygon);
    // Nodes lie in the polygon's plane (validation lets measured polygons warp a little), so
    // their corners and their normal agree, as the uniform mesh's elements do.
    const std::vector<glm::dvec3> v = projected_onto_plane(polygon.vertices);
    const glm::dvec3 plane_normal = polygon_normal(v);
    const int root_surface = static_cast<int>(s);
    if (v.size() == 4) {
      for (const std::array<glm::dvec3, 4>& strip : root_strips(v)) {
        append(strip.data(), 4, -1, root_surface, plane_normal, material.reflectance,
               material.emission, material.emission, 0);
      }
      continue;
    }
    if (v.size() == 3) {
      append(v.data(), 3, -1, root_surface, plane_normal, material.reflectance, material.emission,
             material.emission, 0);
      continue;
    }
    for (size_t k = 1; k + 1 < v.size(); ++k) {
      const glm::dvec3 fan[3] = {v[0], v[k], v[k + 1]};
      append(fan, 3, -1, root_surface, plane_normal, material.reflectance, material.emission,
             material.emission, 0);
    }
  }
  root_count = static_cast<int>(size());
}

void Hierarchy::append(const glm::dvec3* node_corners, int count, int parent_node, int root_surface,
                       glm::dvec3 node_normal, glm::dvec3 rho, glm::dvec3 e, glm::dvec3 b,
                       int node_level) {
  std::array<glm::dvec3, 4> c{};
  for (int k = 0; k < count; ++k) c[k] = node_corners[k];
  corners.push_back(c);
  corner_count.push_back(count);
  normal.push_back(node_normal);
  centroid.push_back(hr_centroid(c.data(), count));
  area.push_back(hr_area(c.data(), count));
  reflectance.push_back(rho);
  emission.push_back(e);
  radiosity.push_back(b);
  gathered.push_back(glm::dvec3(0.0));
  scene_form_factor.push_back(0.0);
  linked_form_factor.push_back(0.0);
  linked_visible_form_factor.push_back(0.0);
  ambient_gain.push_back(glm::dvec3(0.0));
  sent.push_back(b);
  sent_scale.push_back(1.0);
  sent_gain.push_back(glm::dvec3(0.0));
  row_scale.push_back(1.0);
  own_scale.push_back(1.0);
  column_sum.push_back(0.0);
  parent.push_back(parent_node);
  first_child.push_back(-1);
  level.push_back(node_level);
  surface.push_back(root_surface);
  links.emplace_back();
}

void Hierarchy::reserve(size_t count) {
  if (count <= area.capacity()) return;
  const size_t capacity = std::max(count, 2 * area.capacity());
  corners.reserve(capacity);
  corner_count.reserve(capacity);
  normal.reserve(capacity);
  centroid.reserve(capacity);
  area.reserve(capacity);
  reflectance.reserve(capacity);
  emission.reserve(capacity);
  radiosity.reserve(capacity);
  gathered.reserve(capacity);
  scene_form_factor.reserve(capacity);
  linked_form_factor.reserve(capacity);
  linked_visible_form_factor.reserve(capacity);
  ambient_gain.reserve(capacity);
  sent.reserve(capacity);
  sent_scale.reserve(capacity);
  sent_gain.reserve(capacity);
  row_scale.reserve(capacity);
  own_scale.reserve(capacity);
  column_sum.reserve(capacity);
  parent.reserve(capacity);
  first_child.reserve(capacity);
  level.reserve(capacity);
  surface.reserve(capacity);
  links.reserve(capacity);
}

double Hierarchy::emitted_power() const {
  double power = 0.0;
  for (int r = 0; r < root_count; ++r) power += area[r] * channel_sum(emission[r]);
  return power;
}

void Hierarchy::split(int node) {
  const int first = static_cast<int>(size());
  const int count = corner_count[node];
  const std::array<glm::dvec3, 4> parent_corners = corners[node];
  for (int child = 0; child < HR_CHILD_COUNT; ++child) {
    glm::dvec3 child_corners[4] = {};
    hr_child_corners(parent_corners.data(), count, child, child_corners);
    append(child_corners, count, node, surface[node], normal[node], reflectance[node],
           emission[node], radiosity[node], level[node] + 1);
    // Until the next push/pull, the children send as their parent did.
    sent.back() = sent[node];
    sent_scale.back() = sent_scale[node];
    sent_gain.back() = sent_gain[node];
    row_scale.back() = row_scale[node];
    own_scale.back() = own_scale[node];
  }
  first_child[node] = first;
}

Mesh leaf_mesh(const Hierarchy& hierarchy) {
  Mesh mesh;
  const size_t leaves = static_cast<size_t>(
      std::count(hierarchy.first_child.begin(), hierarchy.first_child.end(), -1));
  mesh.elements.reserve(leaves);
  mesh.vertices.reserve(4 * leaves);
  for (size_t n = 0; n < hierarchy.size(); ++n) {
    const int node = static_cast<int>(n);
    if (!hierarchy.is_leaf(node)) continue;
    Element e;
    e.surface = hierarchy.surface[node];
    e.corner_count = hierarchy.corner_count[node];
    for (int k = 0; k < e.corner_count; ++k) {
      e.corners[k] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(hierarchy.corners[node][k]);
    }
    e.centroid = hierarchy.centroid[node];
    e.normal = hierarchy.normal[node];
    e.area = hierarchy.area[node];
    mesh.elements.push_back(e);
  }
  return mesh;
}

Mesh leaf_mesh(const Hierarchy& roots, const std::vector<int>& first_child, int threads) {
  const size_t n = first_child.size();
  const auto bad_tree = [&](size_t node) {
    throw std::logic_error("leaf_mesh: the tree of " + std::to_string(n) + " nodes over " +
                           std::to_string(roots.root_count) + " roots breaks at node " +
                           std::to_string(node) + " (children follow their parent within it)");
  };
  if (n < static_cast<size_t>(roots.root_count)) bad_tree(n);
  // Children come after their parents, so one pass in id order finds every node's root.
  std::vector<int> root_of(n, -1);
  for (int r = 0; r < roots.root_count; ++r) root_of[r] = r;
  for (size_t i = 0; i < n; ++i) {
    const int first = first_child[i];
    if (root_of[i] < 0) bad_tree(i);
    if (first < 0) continue;
    if (static_cast<size_t>(first) <= i || static_cast<size_t>(first) + HR_CHILD_COUNT > n) {
      bad_tree(i);
    }
    for (int c = 0; c < HR_CHILD_COUNT; ++c) root_of[first + c] = root_of[i];
  }
  // Each leaf's element and first vertex, in id order.
  std::vector<int> element_of(n, -1);
  std::vector<int> first_vertex(n, 0);
  size_t leaves = 0, vertices = 0;
  for (size_t i = 0; i < n; ++i) {
    if (first_child[i] >= 0) continue;
    element_of[i] = static_cast<int>(leaves++);
    first_vertex[i] = static_cast<int>(vertices);
    vertices += roots.corner_count[root_of[i]];
  }
  Mesh mesh;
  mesh.elements.resize(leaves);
  mesh.vertices.resize(vertices);

  // The subtrees the workers share: with several, every subtree of more than its share of the
  // nodes is cut into its children's, so that one large root cannot hold up the rest.
  const auto corner_count = [&](int node) { return roots.corner_count[root_of[node]]; };
  const size_t workers = std::clamp<size_t>(n / kLeafMeshNodesPerThread, 1,
                                            static_cast<size_t>(thread_count(threads)));
  std::vector<Subtree> subtrees;
  for (int r = 0; r < roots.root_count; ++r) subtrees.push_back({r, roots.corners[r]});
  if (workers > 1) {
    // The nodes of each subtree, children (which come after their parents) first.
    std::vector<int> subtree_nodes(n, 1);
    for (size_t i = n; i-- > 0;) {
      for (int c = 0; c < HR_CHILD_COUNT && first_child[i] >= 0; ++c) {
        subtree_nodes[i] += subtree_nodes[first_child[i] + c];
      }
    }
    const size_t share = std::max<size_t>(1, n / (kLeafMeshSubtreesPerThread * workers));
    std::vector<Subtree> larger;
    larger.swap(subtrees);
    while (!larger.empty()) {
      const Subtree top = larger.back();
      larger.pop_back();
      if (first_child[top.node] < 0 || static_cast<size_t>(subtree_nodes[top.node]) <= share) {
        subtrees.push_back(top);
        continue;
      }
      for (int c = 0; c < HR_CHILD_COUNT; ++c) {
        larger.push_back(child_of(top, c, corner_count(top.node), first_child));
      }
    }
  }
  // Each subtree depth first; the leaves' elements and vertices are the subtree's own slots.
  parallel_for(subtrees.size(), static_cast<int>(workers), 1, [&](size_t begin, size_t end) {
    std::vector<Subtree> stack;
    for (size_t t = begin; t < end; ++t) {
      stack.push_back(subtrees[t]);
      while (!stack.empty()) {
        const Subtree top = stack.back();
        stack.pop_back();
        const int count = corner_count(top.node);
        if (first_child[top.node] >= 0) {
          for (int c = HR_CHILD_COUNT; c-- > 0;) {
            stack.push_back(child_of(top, c, count, first_child));
          }
          continue;
        }
        const int root = root_of[top.node];
        Element& e = mesh.elements[element_of[top.node]];
        e.surface = roots.surface[root];
        e.corner_count = count;
        for (int k = 0; k < count; ++k) {
          e.corners[k] = first_vertex[top.node] + k;
          mesh.vertices[e.corners[k]] = top.corners[k];
        }
        e.centroid = hr_centroid(top.corners.data(), count);
        e.normal = roots.normal[root];
        e.area = hr_area(top.corners.data(), count);
      }
    }
  });
  return mesh;
}

std::vector<glm::dvec3> leaf_radiosity(const Hierarchy& hierarchy) {
  std::vector<glm::dvec3> b;
  for (size_t n = 0; n < hierarchy.size(); ++n) {
    if (hierarchy.is_leaf(static_cast<int>(n))) b.push_back(hierarchy.radiosity[n]);
  }
  return b;
}

}  // namespace radiosity
