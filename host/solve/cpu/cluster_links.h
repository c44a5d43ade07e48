// Links from root polygons to distant clusters of roots, for the CPU hierarchical solver: what
// replaces the links to every other root, so that initial linking grows as n log n in the roots
// instead of n^2.
#pragma once

#include <vector>

#include "mesh/cluster_tree.h"
#include "mesh/hierarchy.h"
#include "shared/sampling.h"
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

// A link from a cluster of roots to a cluster far from it, where both are small seen from each
// other: every root i of the receiving cluster gathers through F_i = n_i . G (G the vector form
// factor, cl_cluster_to_cluster) and the link's V, without a link of its own. Made only where every
// member faces G (the receiver's normal cone), so that the members' F add up as their area
// vectors do: what the link brings sums down the cluster tree as vectors, and each root takes
// its normal's share.
struct ClusterPairLink {
  int sender : 31;
  bool faint_rays : 1;
  float visibility;
  double form_factor;             // the receiving members' area-weighted mean F, G . N_r / A_r
  glm::dvec3 vector_form_factor;  // G
};

// The cluster links of every root and of every cluster, and what the clusters send. A cluster
// link is a HierarchyLink whose sender is a cluster: root r gathers the radiosity the cluster
// sends through F (node_to_cluster_form_factor at r's receiver samples, unoccluded) and V.
// Receivers are roots, or clusters of them (ClusterPairLink): a link the oracle refines is
// replaced by links to its sender's children (clusters, or the roots of a leaf cluster as
// ordinary links) or from its receiving cluster's children (clusters, or roots), never pushed
// down a root's quadtree; where a root's quadtree needs finer links, it gets them from the
// ordinary links of the clusters' roots.
class ClusterLinks {
 public:
  // `tree` (over h's roots), `evaluator` and `bvh` (null: nothing occludes) must outlive this. A
  // link's visibility takes `rays` rays, `faint_rays` where the link is faint (hr_faint_link).
  ClusterLinks(const Hierarchy& h, const ClusterTree& tree, const LinkEvaluator& evaluator,
               const PolygonBvh* bvh, int receiver_samples, int rays, int faint_rays);

  // The first links: from the root cluster to itself, split (link_pair) into links between
  // clusters far from each other, from roots to clusters far from them and between roots near
  // each other; with their visibility (faint as `thresholds` say), except the links between
  // roots, which are appended to root_links[r] with F > 0 and visibility not yet tested.
  void link_all(const LinkThresholds& thresholds,
                std::vector<std::vector<HierarchyLink>>& root_links, int threads);

  // The oracle (hr_refine) on every link between clusters, top down, the larger cluster split
  // (or the receiver, where the sender is a leaf cluster): the links it makes from roots are
  // left undecided for refine_root, those between roots appended to root_links as link_all
  // appends them. Returns the links made.
  long long refine_pairs(const LinkThresholds& thresholds,
                         std::vector<std::vector<HierarchyLink>>& root_links, int threads);

  // The oracle (hr_refine, the cluster always the side split) on every cluster link of root r:
  // each refined link gives way to links to its cluster's children, those to roots appended to
  // `polygon_links` with F > 0 and visibility not yet tested. A new cluster link casts its rays
  // only when the oracle may keep it. Returns the links made.
  long long refine_root(int r, const LinkThresholds& thresholds,
                        std::vector<HierarchyLink>& polygon_links);

  // Casts again with all the rays the visibility of root r's cluster links that were faint and
  // are no longer.
  void recast_brightened(int r, const LinkThresholds& thresholds);
  // The same for the links between clusters.
  void recast_brightened_pairs(const LinkThresholds& thresholds, int threads);

  // Each cluster's area-weighted mean of what its roots send (t B and t) and of B (the oracle's),
  // from the hierarchy's roots after push/pull, and whether any root emits; the sum of its
  // roots' area vectors times their row scales (for add_column_sums); and what the links between
  // clusters bring, summed down the tree to the leaf clusters (on `threads` threads).
  void pull_senders(int threads);

  // What root r's cluster links, and those of the clusters that hold it, add to its gather
  // (hierarchical.cpp: gather).
  void gather(int r, glm::dvec3& sum, double& linked, double& linked_visible) const;

  // Adds to every root's column sum what the links of the clusters that hold it send through
  // (sum_columns): the receivers' areas times their row scales times F over the cluster's area,
  // summed per cluster in fixed point as sum_columns sums.
  void add_column_sums(std::vector<double>& column_sum, int threads) const;

  long long link_count() const;
  long long pair_link_count() const;
  long long faint_link_count() const;
  const ClusterTree& tree() const { return tree_; }
  const std::vector<HierarchyLink>& links_of(int r) const { return links_[r]; }

 private:
  // What the links between clusters bring to the members of a cluster, as vectors: root i takes
  // n_i . light (per channel) and n_i . (the F sums).
  struct PairGather {
    glm::dvec3 light[3] = {glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
    glm::dvec3 linked{0.0};
    glm::dvec3 linked_visible{0.0};
  };

  double form_factor(int node, int cluster) const;
  // The kernel-weighted unblocked fraction of the rays from node to cluster's members (`faint`:
  // the faint link's rays).
  float visibility(int node, int cluster, bool faint) const;
  // The same from the members of cluster `receiver` to those of cluster `sender`.
  float pair_visibility(int receiver, int sender, bool faint) const;
  // The kernel-weighted unblocked fraction of n rays, ray k from a point of root ends(k).first
  // to one of root ends(k).second (a std::pair), both drawn from `seed`.
  template <class RayEnds>
  float unblocked_kernel_fraction(vs_u64 seed, vs_u32 n, RayEnds ends) const;
  // Whether the link from root r is faint (hr_faint_link) and faint links take fewer rays.
  bool faint(int r, const HierarchyLink& link, const LinkThresholds& thresholds) const;
  bool faint_pair(int receiver, const ClusterPairLink& link, const LinkThresholds& t) const;
  // Links root r (within `radius` of its centroid) to cluster c, or (not far) to its children,
  // depth first, nothing where c lies behind r (cl_behind); visibility not yet tested.
  void link_cut(int r, double radius, int c, std::vector<HierarchyLink>& out,
                std::vector<HierarchyLink>& polygon_links) const;
  // Links root r to every root of leaf cluster c but itself (F > 0), visibility not yet tested.
  void link_members(int r, int c, std::vector<HierarchyLink>& polygon_links) const;
  // Links cluster `receiver` to cluster `sender` (appended to `out`, visibility not yet tested)
  // where each is small seen from the other, the sender does not emit and every member of the
  // receiver faces the link; else split_pair, the sender split where it is too large seen from
  // the receiver (and the larger, or the receiver small). A leaf receiver's roots link on their
  // own (link_roots). Counts the links made in `made`.
  void link_pair(int receiver, int sender, std::vector<ClusterPairLink>& out,
                 std::vector<std::vector<HierarchyLink>>& root_links, long long& made);
  // Replaces the pair by links from `receiver` to the sender's children (`split_sender`), or by
  // those of the receiver's children (left in their pending lists) or, a leaf cluster, of its
  // roots (link_roots).
  void split_pair(int receiver, int sender, bool split_sender, std::vector<ClusterPairLink>& out,
                  std::vector<std::vector<HierarchyLink>>& root_links, long long& made);
  // Links each root of cluster `receiver` to the cut of `sender` far from it (link_cut).
  void link_roots(int receiver, int sender, std::vector<std::vector<HierarchyLink>>& root_links,
                  long long& made);
  // Links cluster c to the senders pending for it (link_pair), then decides (`decide`; else only
  // casts the rays of) its links, those refined replaced as link_pair replaces them. Returns the
  // links made.
  long long resolve_pairs(int c, const LinkThresholds& thresholds, bool decide,
                          std::vector<std::vector<HierarchyLink>>& root_links);
  // resolve_pairs over the clusters, a level of the tree at a time (a cluster writes only its
  // own lists and those below it).
  long long resolve_all_pairs(const LinkThresholds& thresholds, bool decide,
                              std::vector<std::vector<HierarchyLink>>& root_links, int threads);

  const Hierarchy& h_;
  const ClusterTree& tree_;
  const LinkEvaluator& evaluator_;
  const PolygonBvh* bvh_;
  int samples_;
  int rays_;
  int faint_rays_;
  std::vector<std::vector<HierarchyLink>> links_;         // per root
  std::vector<std::vector<ClusterPairLink>> pair_links_;  // per receiving cluster
  std::vector<std::vector<int>> pending_;  // per cluster, senders its parent's split left to it
  std::vector<int> parent_;                // per cluster, -1 for the root cluster
  std::vector<std::vector<int>> levels_;   // the clusters at each depth, in order
  std::vector<int> leaf_cluster_;          // per root, the leaf cluster holding it
  std::vector<glm::dvec3> sent_;           // per cluster
  std::vector<double> sent_scale_;
  std::vector<double> radiosity_;  // summed over channels
  std::vector<unsigned char> emits_;
  std::vector<glm::dvec3> row_weight_;  // sum of A n times the row scale over the members
  std::vector<PairGather> received_;    // per cluster, its links' and its ancestors'
};

}  // namespace radiosity
