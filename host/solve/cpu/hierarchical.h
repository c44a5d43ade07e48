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
  // A new hierarchy of `scene`'s roots, linked.
  void start(const Scene& scene, const SolveSettings& settings);

  struct State;
  const PolygonBvh* bvh_;
  std::unique_ptr<State> state_;
};

// One solve of a HierarchicalCpuSolver. `bvh` null: nothing occludes, every link has
// visibility 1. Double precision, on settings.threads threads; the result does not depend on
// their number or their timing.
HierarchicalResult solve_hierarchical_cpu(const Scene& scene, const PolygonBvh* bvh,
                                          const SolveSettings& settings);

}  // namespace radiosity
