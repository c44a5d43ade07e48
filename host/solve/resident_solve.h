// ResidentSolve: a hierarchical solve kept between changes of the scene's lights and materials
// (radiosity serve), so that a change costs iterations rather than a new hierarchy.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "cl/runtime.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "solve/cpu/hierarchical.h"
#include "solve/opencl/hierarchical_opencl.h"
#include "solve/scene_normalization.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "visibility/bvh.h"

namespace radiosity {

class ResidentSolve {
 public:
  // For Backend::opencl, `runtime` (which must outlive this) keeps its built programs between
  // solves. Throws InputError where solve_hierarchical would.
  ResidentSolve(Scene scene, const SolveSettings& settings, ClRuntime* runtime);
  ~ResidentSolve();

  // The scene with its current materials, in its own units.
  const Scene& scene() const { return scene_; }
  // Replaces material `index`. Throws InputError, and keeps the material it had, for an index
  // out of range, a reflectance outside [0, 1], an emission negative or not finite, or a scene
  // whose light would no longer settle (require_finite_solution).
  void set_material(size_t index, const Material& material);
  // B of the current scene, in its units, with progress_step called after every iteration:
  // iterations from the hierarchy, links and B kept (on the device for OpenCL), splitting
  // further where the new B asks for it. The result stays until the next solve.
  const HierarchicalResult& solve(const std::function<void(long long, double)>& progress_step);
  // Counts the solves whose leaves differ from the solve's before (the first one's too).
  int leaves_version() const { return leaves_version_; }

 private:
  Scene scene_;
  SolveSettings settings_;
  ClRuntime* runtime_;
  // The normalization of the first scene (E stays in its unit), the scene in it, its BVH and
  // the solver that holds the hierarchy.
  SceneNormalization normalization_;
  Scene normalized_;
  std::vector<SkippedEffect> skipped_;
  std::unique_ptr<PolygonBvh> bvh_;
  std::unique_ptr<ResidentHierarchy> solver_;
  // The last solve's result, its leaves in the scene's units, kept while the tree stays.
  HierarchicalResult last_;
  int leaves_version_ = 0;
};

}  // namespace radiosity
