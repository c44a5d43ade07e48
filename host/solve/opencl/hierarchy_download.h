// The device hierarchy read back to the host: the tree, B, the leaves, and the whole hierarchy
// with its links replayed (for --links-of).
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "cl/runtime.h"
#include "mesh/hierarchy.h"

namespace radiosity {

struct HierarchyDevice;

// The first child of every node (-1: a leaf).
std::vector<int> download_tree(HierarchyDevice& device);
// B of every node (RGB and a fourth float that is not used).
std::vector<cl_float4> download_radiosity(HierarchyDevice& device);
// B of the leaves of `first_child`, in node order (as leaf_mesh numbers them).
std::vector<glm::dvec3> radiosity_of_leaves(const std::vector<int>& first_child,
                                            const std::vector<cl_float4>& radiosity);
// The whole hierarchy over `roots` with its links (read back): the splits replayed in the order
// their children were numbered, so the node ids agree.
Hierarchy replay(HierarchyDevice& device, const Hierarchy& roots,
                 const std::vector<int>& first_child, const std::vector<cl_float4>& radiosity);

}  // namespace radiosity
