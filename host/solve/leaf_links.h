// The links one leaf gathers through, for drawing them (--links-of).
#pragma once

#include <vector>

#include "mesh/hierarchy.h"
#include "solve/solution.h"

namespace radiosity {

// The links leaf number `leaf` (in node order, as leaf_mesh numbers them) gathers through: its
// own and those of its ancestors. Empty when there is no such leaf.
std::vector<LinkSegment> links_of_leaf(const Hierarchy& hierarchy, int leaf);

}  // namespace radiosity
