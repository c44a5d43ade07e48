// Hierarchical radiosity on an OpenCL device: the hierarchy lives in device buffers from the
// first link to the result; the host decides and allocates, reading back only counts.
#pragma once

#include <functional>
#include <memory>

#include "cl/runtime.h"
#include "scene/scene.h"
#include "solve/resident_hierarchy.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "visibility/bvh.h"

namespace radiosity {

// The nodes and links the device arrays hold before they first grow (geometrically from there);
// 0 nodes: a share of the device's memory; 0 links: four per starting node. The initial
// linking takes the root pairs in slices of whole receivers, about root_pairs pairs each; 0: as
// many as the candidate arrays hold, and at least 2^20.
struct DeviceHierarchyCapacity {
  size_t nodes = 0;
  size_t links = 0;
  size_t root_pairs = 0;
};

// The capacity that `settings` asks for (device_nodes, device_links; 0: the defaults).
DeviceHierarchyCapacity device_capacity(const HierarchicalSettings& settings);

// The same hierarchy, links and radiosity as solve_hierarchical_cpu (up to float rounding),
// computed in float on the device. `bvh` null: nothing occludes. Throws InputError when the
// device cannot hold the hierarchy.
HierarchicalResult solve_hierarchical_opencl(ClRuntime& runtime, const Scene& scene,
                                             const PolygonBvh* bvh, const SolveSettings& settings,
                                             const DeviceHierarchyCapacity& capacity = {});

// The hierarchy and its links in the device's buffers between solves. `runtime`, `scene` and
// `bvh` must outlive the solver.
class HierarchicalOpenclSolver : public ResidentHierarchy {
 public:
  // The roots on the device; the first solve links them.
  HierarchicalOpenclSolver(ClRuntime& runtime, const Scene& scene, const PolygonBvh* bvh,
                           const SolveSettings& settings,
                           const DeviceHierarchyCapacity& capacity = {});
  ~HierarchicalOpenclSolver() override;
  void set_materials(const Scene& scene) override;
  void set_progress_step(std::function<void(long long, double)> step) override;
  HierarchicalResult solve(LeafMesh leaf_mesh) override;

 private:
  class Solver;
  std::unique_ptr<Solver> solver_;
};

}  // namespace radiosity
