// Solving: mesh + scene + settings -> radiosity per element, by the chosen method and backend.
#pragma once

#include "cl/runtime.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "solve/settings.h"
#include "solve/solution.h"

namespace radiosity {

// `runtime` is the OpenCL device for Backend::opencl (unused by the CPU backend). Throws
// InputError when the problem cannot be solved as asked (too large for the memory, a method
// the backend lacks, too large for the direct method).
Solution solve(const Scene& scene, const Mesh& mesh, const SolveSettings& settings,
               ClRuntime* runtime = nullptr);

// Method::hierarchical: makes its own elements from the scene's polygons (the leaves of the
// refined quadtrees) and solves on them, on the CPU or (Backend::opencl) on `runtime`'s device.
HierarchicalResult solve_hierarchical(const Scene& scene, const SolveSettings& settings,
                                      ClRuntime* runtime = nullptr);

}  // namespace radiosity
