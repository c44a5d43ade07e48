// Hierarchical radiosity on the CPU (HSA91 with visibility): initial linking, then refine with
// the BF oracle, gather and push/pull until B settles.
#pragma once

#include "mesh/hierarchy.h"
#include "scene/scene.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "visibility/bvh.h"

namespace radiosity {

// `bvh` null: nothing occludes, every link has visibility 1. Double precision, on
// settings.threads threads; the result does not depend on their number or their timing.
HierarchicalResult solve_hierarchical_cpu(const Scene& scene, const PolygonBvh* bvh,
                                          const SolveSettings& settings);

// The steps of one iteration after refinement, exposed for tests.
// Bg of every node: rho times the sum of F V B_s over its links (receivers in parallel, each in
// link order).
void gather(Hierarchy& hierarchy, int threads);
// Pushes Bg down and pulls B up: a leaf's B becomes E plus the Bg of itself and every ancestor,
// an interior node's the area-weighted mean of its children's. Returns the change of B over the
// leaves, sum A |B_new - B_old| summed over the channels.
double push_pull(Hierarchy& hierarchy);

// The links leaf number `leaf` (in node order, as leaf_mesh numbers them) gathers through: its
// own and those of its ancestors. Empty when there is no such leaf.
std::vector<LinkSegment> links_of_leaf(const Hierarchy& hierarchy, int leaf);

}  // namespace radiosity
