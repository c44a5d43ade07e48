// The memory a hierarchical solve will take, estimated from the scene and the settings before
// it begins, so that settings which cannot fit (--eps 1e-300) are refused at once instead of
// growing until the system fails.
#include "solve/hierarchy_memory.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <sstream>
#include <string>

#include "util/byte_format.h"
#include "util/input_error.h"
#include "util/memory_budget.h"

namespace radiosity {

namespace {

// The leaves of one root: it splits into four while its children keep min_area
// (hr_may_split), down to max_depth levels.
double leaves_of(double area, double min_area, int max_depth) {
  double leaves = 1.0;
  for (int level = 0; level < max_depth && area / (4.0 * leaves) >= min_area; ++level) {
    leaves *= 4.0;
  }
  return leaves;
}

// Whether some corner of `b` lies in front of the plane of `a`, by more than `tolerance`.
bool in_front_of(const Hierarchy& h, int a, int b, double tolerance) {
  for (int k = 0; k < h.corner_count[b]; ++k) {
    if (glm::dot(h.normal[a], h.corners[b][k] - h.centroid[a]) > tolerance) return true;
  }
  return false;
}

// A number rounded up to one significant digit, as a setting to type: 3.2e-08 -> "4e-08".
std::string rounded_up(double value) {
  const double scale = std::pow(10.0, std::floor(std::log10(value)));
  std::ostringstream text;
  text << std::ceil(value / scale - 1e-9) * scale;
  return text.str();
}

std::string number(double value) {
  std::ostringstream text;
  text.precision(2);
  text << value;
  return text.str();
}

}  // namespace

HierarchyEstimate estimate_hierarchy(const Hierarchy& roots, const HierarchicalSettings& settings) {
  const int n = roots.root_count;
  double total_area = 0.0;
  glm::dvec3 lower(0.0), upper(0.0);
  for (int r = 0; r < n; ++r) {
    total_area += roots.area[r];
    for (int k = 0; k < roots.corner_count[r]; ++k) {
      lower = r == 0 && k == 0 ? roots.corners[r][k] : glm::min(lower, roots.corners[r][k]);
      upper = r == 0 && k == 0 ? roots.corners[r][k] : glm::max(upper, roots.corners[r][k]);
    }
  }
  // Far above rounding: coplanar roots (a polygon's fan of triangles) do not face each other.
  const double tolerance = 1e-9 * glm::length(upper - lower);
  const double min_area = settings.min_area * total_area;
  std::vector<double> leaves(n);
  HierarchyEstimate estimate;
  for (int r = 0; r < n; ++r) {
    leaves[r] = leaves_of(roots.area[r], min_area, settings.max_depth);
    estimate.leaves += leaves[r];
  }
  const int stride = std::max(1, (n + kEstimateReceivers - 1) / kEstimateReceivers);
  double sampled_pairs = 0.0;
  int sampled = 0;
  for (int r = 0; r < n; r += stride, ++sampled) {
    double facing = 0.0;
    for (int s = 0; s < n; ++s) {
      if (s != r && in_front_of(roots, r, s, tolerance) && in_front_of(roots, s, r, tolerance)) {
        facing += leaves[s];
      }
    }
    sampled_pairs += leaves[r] * facing;
  }
  estimate.facing_leaf_pairs = sampled > 0 ? sampled_pairs * n / sampled : 0.0;
  estimate.links = std::min(kLinksPerInverseEps / settings.eps, estimate.facing_leaf_pairs);
  estimate.bytes = estimate.links * kHierarchyBytesPerLink;
  return estimate;
}

void require_hierarchy_memory(const Scene& scene, const HierarchicalSettings& settings,
                              size_t device_bytes, const char* device_name) {
  const Hierarchy roots(scene);
  const HierarchyEstimate estimate = estimate_hierarchy(roots, settings);
  const MemoryBudget budget = memory_budget();
  double room = budget.bytes > 0 ? kMemoryShare * budget.bytes : estimate.bytes;
  std::string limit = "only " + format_bytes(static_cast<double>(budget.bytes)) +
                      " of memory is available " + budget.limited_by;
  if (device_bytes > 0 && kMemoryShare * device_bytes < room) {
    room = kMemoryShare * device_bytes;
    limit = std::string(device_name) + " has " + format_bytes(static_cast<double>(device_bytes));
  }
  if (estimate.bytes <= room) return;

  // Links that surely fit, and the settings that make no more than those.
  const double links_that_fit = room / kMostHierarchyBytesPerLink;
  std::string fits =
      "use --eps " + rounded_up(kMostLinksPerInverseEps / links_that_fit) + " or more";
  HierarchicalSettings coarser = settings;
  coarser.min_area = settings.min_area * std::sqrt(estimate.facing_leaf_pairs / links_that_fit);
  while (coarser.min_area < 1.0 &&
         estimate_hierarchy(roots, coarser).facing_leaf_pairs > links_that_fit) {
    coarser.min_area *= 2.0;
  }
  if (coarser.min_area < 1.0)
    fits += ", or --min-area " + rounded_up(coarser.min_area) + " or more";
  std::ostringstream settings_text;
  settings_text << "--eps " << settings.eps << ", --min-area " << settings.min_area
                << " and --max-depth " << settings.max_depth;
  throw InputError("hierarchical radiosity",
                   settings_text.str() + " would make about " + number(estimate.links) +
                       " links between up to " + number(estimate.leaves) + " leaves, at least " +
                       format_bytes(estimate.bytes) + ", but " + limit + "; " +
                       number(links_that_fit) + " links surely fit: " + fits);
}

void require_refinement_memory(double new_links) {
  // The most a link took: the round also copies the lists it changes.
  const double bytes = new_links * kMostHierarchyBytesPerLink;
  if (bytes < kUncheckedGrowth) return;
  const MemoryBudget budget = memory_budget();
  if (budget.bytes == 0 || bytes <= kMemoryShare * budget.bytes) return;
  throw InputError("hierarchical radiosity", "refining would add about " + number(new_links) +
                                                 " links (" + format_bytes(bytes) + "), but only " +
                                                 format_bytes(static_cast<double>(budget.bytes)) +
                                                 " of memory is left " + budget.limited_by +
                                                 "; use a larger --eps or --min-area, or a smaller "
                                                 "--max-depth");
}

}  // namespace radiosity
