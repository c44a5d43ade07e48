// The memory a hierarchical solve will take, estimated from the scene and the settings before
// it begins, so that settings which cannot fit (--eps 1e-300) are refused at once instead of
// growing until the system fails.
#pragma once

#include <cstddef>

#include "mesh/hierarchy.h"
#include "scene/scene.h"
#include "solve/settings.h"

namespace radiosity {

// Links per 1 / eps that a hierarchy makes where min-area and max-depth do not stop its
// refinement: the scenes in scenes/ made 0.31 (two facing plates, whose light mostly escapes)
// to 10.7 at eps 1e-3 to 1e-5. The estimate that refuses takes less than the least (so that
// nothing that fits is refused), the settings it proposes the most (so that they do fit).
constexpr double kLinksPerInverseEps = 0.25;
constexpr double kMostLinksPerInverseEps = 11.0;
// Bytes per link, its share of the nodes included: the CPU solver's resident memory grew by 51
// (the Cornell box at eps 1e-7, 16 million links) to 150 bytes per link on those runs; the
// device's arrays hold each link several times (docs/HIERARCHICAL_DEVICE.md).
constexpr double kHierarchyBytesPerLink = 40.0;
constexpr double kMostHierarchyBytesPerLink = 150.0;

struct HierarchyEstimate {
  double leaves = 0.0;  // the most that min-area and max-depth allow
  // Leaf pairs on facing roots (either in front of the other's plane): as many links as the
  // finest refinement can make, which a tiny eps reaches.
  double facing_leaf_pairs = 0.0;
  double links = 0.0;  // the fewer of kLinksPerInverseEps / eps and facing_leaf_pairs
  double bytes = 0.0;  // links times kHierarchyBytesPerLink
};

// Samples at most about kEstimateReceivers roots as receivers (every root as a sender), so that
// the estimate stays fast for scenes of many polygons.
constexpr int kEstimateReceivers = 1024;
HierarchyEstimate estimate_hierarchy(const Hierarchy& roots, const HierarchicalSettings& settings);

// Throws InputError (exit code 2) when the estimate is more than kMemoryShare of the memory
// budget (util/memory_budget.h) or, for `device_bytes` > 0, of the device's memory; the message
// names the settings, the limit and the --eps and --min-area that fit by the larger figures above.
void require_hierarchy_memory(const Scene& scene, const HierarchicalSettings& settings,
                              size_t device_bytes, const char* device_name);

// During the solve, before a refinement round makes `new_links` more links: throws InputError
// (exit code 2) when they would take, at kMostHierarchyBytesPerLink, more than kMemoryShare of
// the memory left now, so that a hierarchy the estimate let through stops cleanly instead of
// exhausting memory. Rounds that add less than kUncheckedGrowth bytes are not checked.
constexpr double kUncheckedGrowth = double(64 << 20);
void require_refinement_memory(double new_links);

}  // namespace radiosity
