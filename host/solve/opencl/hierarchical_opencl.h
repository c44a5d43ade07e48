// Hierarchical radiosity on an OpenCL device: the hierarchy lives in device buffers from the
// first link to the result; the host decides and allocates, reading back only counts.
#pragma once

#include "cl/runtime.h"
#include "scene/scene.h"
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

// The same hierarchy, links and radiosity as solve_hierarchical_cpu (up to float rounding),
// computed in float on the device. `bvh` null: nothing occludes. Throws InputError when the
// device cannot hold the hierarchy.
HierarchicalResult solve_hierarchical_opencl(ClRuntime& runtime, const Scene& scene,
                                             const PolygonBvh* bvh, const SolveSettings& settings,
                                             const DeviceHierarchyCapacity& capacity = {});

}  // namespace radiosity
