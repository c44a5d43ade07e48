// Links from root polygons to distant clusters of roots, for the CPU hierarchical solver: what
// replaces the links to every other root, so that initial linking grows as n log n in the roots
// instead of n^2.
#pragma once

#include <vector>

#include "mesh/cluster_tree.h"
#include "mesh/hierarchy.h"
#include "solve/cpu/link_evaluator.h"
#include "visibility/bvh.h"

namespace radiosity {

// The cluster links of every root and what the clusters send. A cluster link is a HierarchyLink
// whose sender is a cluster: root r gathers the radiosity the cluster sends through F
// (node_to_cluster_form_factor at r's receiver samples, unoccluded) and V. Receivers are always
// roots: a link
// the oracle refines is replaced by links to its cluster's children (clusters, or the roots of a
// leaf cluster as ordinary links), never pushed down the receiver's quadtree; where a root's
// quadtree needs finer links, it gets them from the ordinary links of the clusters' roots.
class ClusterLinks {
 public:
  // `tree` (over h's roots), `evaluator` and `bvh` (null: nothing occludes) must outlive this.
  ClusterLinks(const Hierarchy& h, const ClusterTree& tree, const LinkEvaluator& evaluator,
               const PolygonBvh* bvh, int receiver_samples, int rays);

  // The first links of root r: to the clusters of the coarsest cut of the tree far from it
  // (cl_far), with their visibility; the roots of leaf clusters near it are appended to
  // `polygon_links` with F > 0 and visibility not yet tested. Root r's lists only.
  void link_root(int r, std::vector<HierarchyLink>& polygon_links);

  // The oracle (hr_refine, the cluster always the side split) on every cluster link of root r:
  // each refined link gives way to links to its cluster's children, those to roots appended to
  // `polygon_links` with their visibility. Returns the links made.
  long long refine_root(int r, double eps, double shadow_eps,
                        std::vector<HierarchyLink>& polygon_links);

  // Each cluster's area-weighted mean of what its roots send (t B and t) and of B (the oracle's),
  // from the hierarchy's roots after push/pull; and whether any root emits.
  void pull_senders();

  // What root r's cluster links add to its gather (hierarchical.cpp: gather).
  void gather(int r, glm::dvec3& sum, double& linked, double& linked_visible) const;

  // Adds to every root's column sum what the links of the clusters that hold it send through
  // (sum_columns): the receivers' areas times their row scales times F over the cluster's area.
  void add_column_sums(std::vector<double>& column_sum) const;

  long long link_count() const;
  const ClusterTree& tree() const { return tree_; }
  const std::vector<HierarchyLink>& links_of(int r) const { return links_[r]; }

 private:
  double form_factor(int node, int cluster) const;
  float visibility(int node, int cluster) const;
  // Links root r (within `radius` of its centroid) to cluster c, or (not far) to its children,
  // depth first.
  void link_cut(int r, double radius, int c, std::vector<HierarchyLink>& out,
                std::vector<HierarchyLink>& polygon_links, bool polygon_visibility) const;
  // Links root r to every root of leaf cluster c but itself (F > 0), with their visibility when
  // `polygon_visibility`.
  void link_members(int r, int c, std::vector<HierarchyLink>& polygon_links,
                    bool polygon_visibility) const;

  const Hierarchy& h_;
  const ClusterTree& tree_;
  const LinkEvaluator& evaluator_;
  const PolygonBvh* bvh_;
  int samples_;
  int rays_;
  std::vector<std::vector<HierarchyLink>> links_;  // per root
  std::vector<glm::dvec3> sent_;                 // per cluster
  std::vector<double> sent_scale_;
  std::vector<double> radiosity_;  // summed over channels
  std::vector<unsigned char> emits_;
};

}  // namespace radiosity
