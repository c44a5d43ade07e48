// Hierarchical radiosity on the CPU (HSA91 with visibility): initial linking, then refine with
// the BF oracle, gather and push/pull until B settles.
#pragma once

#include <functional>
#include <memory>

#include "mesh/hierarchy.h"
#include "scene/scene.h"
#include "solve/resident_hierarchy.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "visibility/bvh.h"

namespace radiosity {

// `bvh` null: nothing occludes, every link has visibility 1. Double precision, on
// settings.threads threads; the result does not depend on their number or their timing.
HierarchicalResult solve_hierarchical_cpu(const Scene& scene, const PolygonBvh* bvh,
                                          const SolveSettings& settings);

// The hierarchy and its links in host memory. `scene` and `bvh` must outlive the solver.
class HierarchicalCpuSolver : public ResidentHierarchy {
 public:
  // The roots and their links (the initial linking).
  HierarchicalCpuSolver(const Scene& scene, const PolygonBvh* bvh, const SolveSettings& settings);
  ~HierarchicalCpuSolver() override;
  void set_materials(const Scene& scene) override;
  void set_progress_step(std::function<void(long long, double)> step) override;
  HierarchicalResult solve(LeafMesh leaf_mesh) override;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

class ClusterLinks;

// The steps of one iteration after refinement, exposed for tests; `clusters` the roots' links to
// clusters, null where the roots are not clustered.
// Bg of every node: rho times the sum of F V B_s over its links (receivers in parallel, each in
// link order), and the sums of its links' F without and with visibility.
void gather(Hierarchy& hierarchy, int threads, const ClusterLinks* clusters = nullptr);

// What push_pull sums over the leaves, per RGB channel where a vector.
struct PushPullSums {
  double change = 0.0;         // sum A |B_new - B_old|, channels summed
  glm::dvec3 step_power{0.0};  // sum A (B_new - B_old)
  glm::dvec3 escape{0.0};      // sum A (1 - rho kappa), kappa the leaf's normalized sum of F V
  double area = 0.0;
};
// Pushes Bg down and pulls B up: a leaf's B becomes E plus its own Bg plus the Bg of every
// ancestor scaled by hr_link_normalization of its scene form factor and the F of its own and
// inherited links; it sends t B, t a step (with `balance_columns`; else as before) towards
// hr_column_normalization of its scene form factor and the column sums of it and its ancestors
// (sum_columns); an interior node's values the area-weighted means of its children's.
PushPullSums push_pull(Hierarchy& hierarchy, bool balance_columns = true);
// Adds the ambient step of push_pull's sums (shared/ambient_correction.h) to every node's B (and
// what it sends): its ambient gain times the scale, which it returns.
glm::dvec3 add_ambient_step(Hierarchy& hierarchy, const PushPullSums& sums);
// The column sum of every node: sum over the links it sends through of the receiver's area
// (times its leaves' mean row scale, for a receiver that is not a leaf) times F over the
// sender's area. Before push_pull, which takes the column scales from them.
void sum_columns(Hierarchy& hierarchy, const ClusterLinks* clusters = nullptr);
}  // namespace radiosity
