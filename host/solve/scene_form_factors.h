// The scene form factor of hierarchy nodes, which both hierarchical solvers normalize links by.
#pragma once

#include <cstddef>

#include "mesh/cluster_tree.h"
#include "mesh/hierarchy.h"

namespace radiosity {

// The scene form factor of the leaves among nodes [first, size) (push_pull asks only a leaf's):
// the analytic F from the leaf's `receiver_samples`^2 samples to every root polygon, unoccluded.
// With `clusters`, the clusters far from the leaf count by their far-field form factor
// (node_to_cluster_form_factor), as the leaf's links to them do; the roots near it analytically.
void set_scene_form_factors(Hierarchy& hierarchy, size_t first, int receiver_samples, int threads,
                            const ClusterTree* clusters = nullptr);

}  // namespace radiosity
