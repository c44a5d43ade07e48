// ClusterTree: a bounding-volume hierarchy of clusters above a hierarchy's root polygons, so
// that a root can see distant groups of polygons through one link each instead of one per
// polygon (Smits, Arvo and Greenberg 1994; Sillion 1995).
#pragma once

#include <vector>

#include "mesh/hierarchy.h"
#include "shared/cluster_formfactor.h"

namespace radiosity {

// A cluster holds at most this many roots without children of its own.
constexpr int kClusterLeafRoots = 2;

// Clusters in depth-first order: a cluster's first child follows it, so a pass in index order
// meets every cluster before its children and a pass in reverse order after them. The roots of
// cluster c are members[first_member[c] .. first_member[c] + member_count[c]).
struct ClusterTree {
  // Groups the roots of `hierarchy` by whether they emit and by the axis direction they face,
  // then splits each group at the median of their centroids along the longest axis of their
  // bounds until at most kClusterLeafRoots are left.
  explicit ClusterTree(const Hierarchy& hierarchy);

  size_t size() const { return shape.size(); }
  bool is_leaf(int cluster) const { return second_child[cluster] < 0; }
  int first_child(int cluster) const { return cluster + 1; }

  std::vector<ClusterShape> shape;
  std::vector<int> second_child;  // -1 for a leaf cluster, whose children are its roots
  std::vector<int> first_member;
  std::vector<int> member_count;
  std::vector<int> members;           // root ids, each cluster's contiguous
  std::vector<double> area_before;    // sum of the areas of members[0 .. i), for sampling
};

// The shape of the given roots (their areas, normals, centroids and corners).
ClusterShape cluster_shape(const Hierarchy& hierarchy, const int* roots, int count);

// The largest distance from a node's centroid to its corners.
double node_radius(const Hierarchy& hierarchy, int node);
// F from node `node` to a cluster far from it: cl_point_to_cluster averaged over the node's
// n x n receiver samples (ff_receiver_sample), as ff_element_to_element averages over them.
double node_to_cluster_form_factor(const Hierarchy& hierarchy, int node, const ClusterShape& shape,
                                   int n);

}  // namespace radiosity
