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

// Replacements per work-group of the kernel that makes and settles a round's replacements
// (replace_links) in a launch over `bound` of them: 16 work-items cast each one's rays, so 16 per
// group of 256, doubled up to 256 (one per work-item, for the form factors) while the groups
// still number `groups_per_unit` per compute unit; 0: 16 always.
size_t replacements_per_group(size_t bound, int groups_per_unit, unsigned compute_units);

}  // namespace radiosity
