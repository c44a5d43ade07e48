// Hierarchy: the quadtrees of hierarchical radiosity, nodes in flat arrays, links per receiver.
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <vector>

#include "mesh/mesh.h"
#include "scene/scene.h"

namespace radiosity {

// A gather link: its receiver (the node whose list holds it) gathers B of `sender` through it.
// 16 bytes: the flag shares the sender's word (node ids stay far below 2^30).
struct HierarchyLink {
  HierarchyLink() : HierarchyLink(0, 1.0f, 0.0) {}
  HierarchyLink(int sender_node, float unblocked_fraction, double unoccluded_form_factor)
      : sender(sender_node),
        faint_rays(false),
        visibility(unblocked_fraction),
        form_factor(unoccluded_form_factor) {}

  int sender : 31;
  bool faint_rays : 1;  // V from the faint link's rays (HierarchicalSettings::faint_rays)
  float visibility;     // unoccluded fraction of the rays, a multiple of 1 / rays
  double form_factor;   // F from the receiver to the sender, without occlusion
};
static_assert(sizeof(HierarchyLink) == 16, "a link is 16 bytes");

// Nodes in structure-of-arrays vectors indexed by node id, as a device would hold them. The
// roots come first: one per input triangle or quad (several strips for a quad more than four
// times as long as wide), one per fan triangle of an n-gon (from its first vertex). A node's four
// children are contiguous and come after it, so a pass in id order meets every parent before its
// children.
struct Hierarchy {
  explicit Hierarchy(const Scene& scene);

  size_t size() const { return area.size(); }
  bool is_leaf(int node) const { return first_child[node] < 0; }
  // Room for `count` nodes, growing geometrically, so a round of splits moves the arrays at
  // most once.
  void reserve(size_t count);
  // Appends the four children of leaf `node` (cut at the edge midpoints,
  // shared/hierarchy_geometry.h) with its material, its radiosity as their first estimate and no
  // links.
  void split(int node);
  // Sum of A E over the roots, channels summed: the power the scene emits.
  double emitted_power() const;

  int root_count = 0;
  // Geometry.
  std::vector<std::array<glm::dvec3, 4>> corners;  // counter-clockwise about the normal
  std::vector<int> corner_count;                   // 3 or 4
  std::vector<glm::dvec3> normal;                  // the plane normal of the root polygon
  std::vector<glm::dvec3> centroid;
  std::vector<double> area;
  // Material and radiosity, per RGB channel.
  std::vector<glm::dvec3> reflectance;
  std::vector<glm::dvec3> emission;
  std::vector<glm::dvec3> radiosity;  // B: at a leaf E + gathered from above, else the children's
                                      // area-weighted mean
  std::vector<glm::dvec3> gathered;   // Bg: rho * sum of F V B_s over the node's own links
  // Form factors without occlusion: from the node to every root polygon (what its links, its
  // own and its ancestors', must add up to; set by the solver), and summed over its own links,
  // without and with their visibility.
  std::vector<double> scene_form_factor;
  std::vector<double> linked_form_factor;
  std::vector<double> linked_visible_form_factor;
  // rho kappa, kappa a leaf's normalized sum of F V (its gain per unit of constant radiosity,
  // shared/ambient_correction.h); the children's area-weighted mean above.
  std::vector<glm::dvec3> ambient_gain;
  // The columns' balance (hr_column_normalization): what a leaf sends (its column scale t times
  // B), t itself and t times its ambient gain, the children's area-weighted means above; the
  // leaves' row scale (of what they inherit) and the scale of their own links
  // (hr_own_normalization), both averaged above too; per node the column sum of the links it
  // sends through.
  std::vector<glm::dvec3> sent;
  std::vector<double> sent_scale;
  std::vector<glm::dvec3> sent_gain;
  std::vector<double> row_scale;
  std::vector<double> own_scale;
  std::vector<double> column_sum;
  // Tree.
  std::vector<int> parent;       // -1 for a root
  std::vector<int> first_child;  // -1 for a leaf
  std::vector<int> level;        // 0 for a root
  std::vector<int> surface;      // the input polygon of the root
  // Gather links, per receiver node.
  std::vector<std::vector<HierarchyLink>> links;

 private:
  // By value: the arguments may come from the arrays that grow.
  void append(const glm::dvec3* node_corners, int count, int parent_node, int root_surface,
              glm::dvec3 node_normal, glm::dvec3 rho, glm::dvec3 e, glm::dvec3 b, int node_level);
};

// The leaves as a mesh, in node order: one element per leaf, with its own copy of its corners.
Mesh leaf_mesh(const Hierarchy& hierarchy);
// Nodes per thread of leaf_mesh(roots, first_child, threads) at least. Cutting a node takes
// about 40 ns (4.2 ms for the 100,000 nodes of 75,000 leaves on one core of the development
// machine), so a thread's share is 0.7 ms or more, far above the tens of microseconds a thread
// takes to start.
constexpr size_t kLeafMeshNodesPerThread = 16384;
// The same for the tree that `first_child` gives over the roots of `roots` (a hierarchy not yet
// split), its nodes numbered as Hierarchy::split would number them: the leaves' corners come
// from their roots' by the same cuts, without building the interior nodes. The subtrees are cut
// on up to `threads` threads (0: every hardware thread), one per kLeafMeshNodesPerThread nodes
// at most; the mesh is the same whatever their number. Throws std::logic_error for a tree whose
// children do not come after their parents within it.
Mesh leaf_mesh(const Hierarchy& roots, const std::vector<int>& first_child, int threads);
// B of the leaves in the order of leaf_mesh.
std::vector<glm::dvec3> leaf_radiosity(const Hierarchy& hierarchy);

}  // namespace radiosity
