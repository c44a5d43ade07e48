// ResidentHierarchy: a hierarchical solver whose hierarchy and links outlive a solve (live
// mode, radiosity serve), on the CPU (HierarchicalCpuSolver) or a device
// (HierarchicalOpenclSolver).
#pragma once

#include <functional>

#include "scene/scene.h"
#include "solve/solution.h"

namespace radiosity {

// Whether solve() makes its result's leaf mesh every time, or only when the tree is not the one
// of the solve before (grown, or built again; live mode, whose page keeps the mesh; else the
// leaves are empty).
enum class LeafMesh { every_solve, when_grown };

// After a change of E or rho, solve() iterates again from the hierarchy, links and B it kept,
// refining once B has settled where the new B asks for it. The system is linear in E, so the
// links, made for the scene's geometry, carry any light; only clusters, which keep the roots
// that emit apart, are built again (with all below them) when other roots emit.
class ResidentHierarchy {
 public:
  virtual ~ResidentHierarchy() = default;
  // E and rho of every node from the materials of `scene`, the same polygons as the solver's.
  virtual void set_materials(const Scene& scene) = 0;
  // Replaces SolveSettings::progress_step (iteration, residual) of the next solves.
  virtual void set_progress_step(std::function<void(long long, double)> step) = 0;
  // Refine, gather, push/pull until B settles; the result is the hierarchy's leaves (as
  // `leaf_mesh` asks) and their B.
  virtual HierarchicalResult solve(LeafMesh leaf_mesh) = 0;
};

}  // namespace radiosity
