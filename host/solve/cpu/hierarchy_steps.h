// The steps of a hierarchical iteration after refinement, on the CPU: gather, the column sums,
// push/pull and the ambient step (exposed for tests).
#pragma once

#include <glm/vec3.hpp>

#include "mesh/hierarchy.h"

namespace radiosity {

class ClusterLinks;

// `clusters` below: the links to clusters, null where the roots are not clustered.

// Bg of every node: rho times the sum of F V B_s over its links (receivers in parallel, each in
// link order), and the sums of its links' F without and with visibility.
void gather(Hierarchy& hierarchy, int threads, const ClusterLinks* clusters = nullptr);

// What push_pull sums over the leaves, per RGB channel where a vector.
struct PushPullSums {
  double change = 0.0;         // sum A |B_new - B_old|, channels summed
  glm::dvec3 step_power{0.0};  // sum A (B_new - B_old)
  glm::dvec3 escape{0.0};      // sum A (1 - rho kappa), kappa the leaf's normalized sum of F V
  double area = 0.0;
};
// Pushes Bg down and pulls B up: a leaf's B becomes E plus its own Bg plus the Bg of every
// ancestor scaled by hr_link_normalization of its scene form factor and the F of its own and
// inherited links; it sends t B, t a step (with `balance_columns`; else as before) towards
// hr_column_normalization of its scene form factor and the column sums of it and its ancestors
// (sum_columns); an interior node's values the area-weighted means of its children's.
PushPullSums push_pull(Hierarchy& hierarchy, bool balance_columns = true);
// Adds the ambient step of push_pull's sums (shared/ambient_correction.h) to every node's B (and
// what it sends): its ambient gain times the scale, which it returns, down to no less than 0
// (ambient_step_of).
glm::dvec3 add_ambient_step(Hierarchy& hierarchy, const PushPullSums& sums);
// The column sum of every node: sum over the links it sends through of the receiver's area
// (times its leaves' mean row scale, for a receiver that is not a leaf) times F over the
// sender's area, in fixed point (util/fixed_point_sums.h): the same bits on any number of threads.
// Before push_pull, which takes the column scales from them.
void sum_columns(Hierarchy& hierarchy, int threads, const ClusterLinks* clusters = nullptr);
}  // namespace radiosity
