// Solution: the radiosity of every element and the statistics of the solve that produced it.
#pragma once

#include <glm/vec3.hpp>
#include <map>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace radiosity {

// An effect the scene did not call for, so the solver left it out, and why.
struct SkippedEffect {
  std::string effect;
  std::string reason;
};

struct Solution {
  std::vector<glm::dvec3> radiosity;  // B per element (W/m^2 in the scene's units)
  int iterations = 0;                 // sweeps (Jacobi, Gauss-Seidel) or shots (progressive)
  bool converged = false;
  // Why converged is false (solve/solution_check.h); empty when it is true.
  std::string not_converged_reason;
  double residual = 0.0;  // relative: unconverged power over emitted power
  long long links = 0;    // interacting element pairs (non-zero form factors)
  std::map<std::string, double> timings_s;
  std::vector<SkippedEffect> skipped;
};

// One iteration of hierarchical radiosity: refine (until no link wants it), gather, push/pull.
struct IterationStats {
  long long links_added = 0;  // links made by refinement (kept after their visibility test)
  long long links = 0;        // links after refinement
  long long leaves = 0;
  int refine_rounds = 0;  // passes over the new links until none was refined
  double residual = 0.0;  // change of B, as Solution::residual
  // Wall-clock seconds per phase. refine: oracle decisions, splitting nodes, moving links;
  // form_factors: making the new links and their F; visibility: their rays.
  double refine_s = 0.0;
  double form_factors_s = 0.0;
  double visibility_s = 0.0;
  double gather_s = 0.0;
  double push_pull_s = 0.0;
  // OpenCL: bytes read from or written to the device in the iteration (counts and the change
  // of B; never per-node or per-link data). 0 on the CPU.
  long long transfer_bytes = 0;
};

struct HierarchyStats {
  long long nodes = 0;
  long long leaves = 0;
  int depth = 0;  // the deepest level reached (roots are level 0)
  long long initial_links = 0;
  // Clusters above the roots, and the links to them at the end (0 and 0 unclustered): from roots
  // and from clusters, of which from clusters.
  long long clusters = 0;
  long long cluster_links = 0;
  long long cluster_pair_links = 0;
  // Links at the end whose visibility took the faint link's rays (clustered solves only).
  long long faint_links = 0;
  std::vector<IterationStats> iterations;
  // OpenCL: bytes moved before the first iteration (roots, BVH, initial linking's counts) and
  // after the last (the tree and B, to rebuild the leaves on the host); times the device grew
  // its node or link arrays.
  long long setup_bytes = 0;
  long long result_bytes = 0;
  int capacity_growths = 0;
};

// Hierarchical radiosity makes its own elements: the leaves, with B in solution.radiosity.
// A gather link drawn as a segment from the receiving node's centroid to the sender's.
struct LinkSegment {
  glm::dvec3 receiver{0.0};
  glm::dvec3 sender{0.0};
  double visibility = 1.0;
};

struct HierarchicalResult {
  Mesh leaves;  // empty from a ResidentHierarchy's solve that needed no new leaf mesh
  Solution solution;
  HierarchyStats stats;
  // The links one leaf gathers through (its own and its ancestors'), when
  // HierarchicalSettings::links_of names a leaf.
  std::vector<LinkSegment> links_of_leaf;
};

}  // namespace radiosity
