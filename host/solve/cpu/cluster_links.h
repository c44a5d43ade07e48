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

// An iteration's thresholds for links, in the scene's units: the oracle's power thresholds
// (hr_refine) and the scene's mean radiosity (hr_faint_link). All 0 before the first refinement.
struct LinkThresholds {
  double eps = 0.0;
  double shadow_eps = 0.0;
  double mean_radiosity = 0.0;
};

// The cluster links of every root and what the clusters send. A cluster link is a HierarchyLink
// whose sender is a cluster: root r gathers the radiosity the cluster sends through F
// (node_to_cluster_form_factor at r's receiver samples, unoccluded) and V. Receivers are always
// roots: a link
// the oracle refines is replaced by links to its cluster's children (clusters, or the roots of a
// leaf cluster as ordinary links), never pushed down the receiver's quadtree; where a root's
// quadtree needs finer links, it gets them from the ordinary links of the clusters' roots.
class ClusterLinks {
 public:
  // `tree` (over h's roots), `evaluator` and `bvh` (null: nothing occludes) must outlive this. A
  // link's visibility takes `rays` rays, `faint_rays` where the link is faint (hr_faint_link).
  ClusterLinks(const Hierarchy& h, const ClusterTree& tree, const LinkEvaluator& evaluator,
               const PolygonBvh* bvh, int receiver_samples, int rays, int faint_rays);

  // The first links of root r: to the clusters of the coarsest cut of the tree far from it
  // (cl_far), with their visibility (faint as `thresholds` say); the roots of leaf clusters near
  // it are appended to `polygon_links` with F > 0 and visibility not yet tested. Root r's lists
  // only.
  void link_root(int r, const LinkThresholds& thresholds,
                 std::vector<HierarchyLink>& polygon_links);

  // The oracle (hr_refine, the cluster always the side split) on every cluster link of root r:
  // each refined link gives way to links to its cluster's children, those to roots appended to
  // `polygon_links` with F > 0 and visibility not yet tested. A new cluster link casts its rays
  // only when the oracle may keep it. Returns the links made.
  long long refine_root(int r, const LinkThresholds& thresholds,
                        std::vector<HierarchyLink>& polygon_links);

  // Casts again with all the rays the visibility of root r's cluster links that were faint and
  // are no longer.
  void recast_brightened(int r, const LinkThresholds& thresholds);

  // Each cluster's area-weighted mean of what its roots send (t B and t) and of B (the oracle's),
  // from the hierarchy's roots after push/pull; and whether any root emits.
  void pull_senders();

  // What root r's cluster links add to its gather (hierarchical.cpp: gather).
  void gather(int r, glm::dvec3& sum, double& linked, double& linked_visible) const;

  // Adds to every root's column sum what the links of the clusters that hold it send through
  // (sum_columns): the receivers' areas times their row scales times F over the cluster's area,
  // summed per cluster in fixed point as sum_columns sums.
  void add_column_sums(std::vector<double>& column_sum, int threads) const;

  long long link_count() const;
  long long faint_link_count() const;
  const ClusterTree& tree() const { return tree_; }
  const std::vector<HierarchyLink>& links_of(int r) const { return links_[r]; }

 private:
  double form_factor(int node, int cluster) const;
  // The kernel-weighted unblocked fraction of the rays from node to cluster's members (`faint`:
  // the faint link's rays).
  float visibility(int node, int cluster, bool faint) const;
  // Whether the link from root r is faint (hr_faint_link) and faint links take fewer rays.
  bool faint(int r, const HierarchyLink& link, const LinkThresholds& thresholds) const;
  // Links root r (within `radius` of its centroid) to cluster c, or (not far) to its children,
  // depth first, nothing where c lies behind r (cl_behind); visibility not yet tested.
  void link_cut(int r, double radius, int c, std::vector<HierarchyLink>& out,
                std::vector<HierarchyLink>& polygon_links) const;
  // Links root r to every root of leaf cluster c but itself (F > 0), visibility not yet tested.
  void link_members(int r, int c, std::vector<HierarchyLink>& polygon_links) const;

  const Hierarchy& h_;
  const ClusterTree& tree_;
  const LinkEvaluator& evaluator_;
  const PolygonBvh* bvh_;
  int samples_;
  int rays_;
  int faint_rays_;
  std::vector<std::vector<HierarchyLink>> links_;  // per root
  std::vector<glm::dvec3> sent_;                   // per cluster
  std::vector<double> sent_scale_;
  std::vector<double> radiosity_;  // summed over channels
  std::vector<unsigned char> emits_;
};

}  // namespace radiosity
