// The device hierarchy read back to the host: the tree, B, the leaves, and the whole hierarchy
// with its links replayed (for --links-of).
#pragma once

#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "cl/pinned_host_memory.h"
#include "cl/runtime.h"
#include "mesh/hierarchy.h"

namespace radiosity {

struct HierarchyDevice;

// The first child of every node (-1: a leaf).
std::vector<int> download_tree(HierarchyDevice& device);
// B of every node read back into pinned memory that stays for the next reads, growing with the
// nodes: a read into pageable memory may go through a staging copy of the driver's, and new
// memory is paged in at its first touch, which a relight in live mode would pay each time.
class RadiosityReader {
 public:
  // B of every node (RGB and a fourth float that is not used), valid until the next read.
  const cl_float4* read(HierarchyDevice& device);

 private:
  std::unique_ptr<PinnedHostMemory> memory_;
};
// B of the leaves of `first_child`, in node order (as leaf_mesh numbers them), from B of every
// node.
std::vector<glm::dvec3> radiosity_of_leaves(const std::vector<int>& first_child,
                                            const cl_float4* radiosity);
// The whole hierarchy over `roots` with its links (read back): the splits replayed in the order
// their children were numbered, so the node ids agree.
Hierarchy replay(HierarchyDevice& device, const Hierarchy& roots,
                 const std::vector<int>& first_child, const cl_float4* radiosity);

}  // namespace radiosity
