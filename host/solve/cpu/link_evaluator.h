// Form factors and visibility of the links of one hierarchy, for the CPU hierarchical solver.
#pragma once

#include <optional>

#include "mesh/hierarchy.h"
#include "scene/scene.h"
#include "solve/settings.h"
#include "util/spread_counter.h"
#include "visibility/bvh.h"
#include "visibility/pair_occluders.h"

namespace radiosity {

// Form factors and visibility of links between the nodes of one hierarchy.
class LinkEvaluator {
 public:
  LinkEvaluator(const Scene& scene, const Hierarchy& hierarchy, const PolygonBvh* bvh,
                const SolveSettings& settings);

  // F from receiver to sender, unoccluded (hr_link_form_factor).
  double form_factor(int receiver, int sender) const;

  // The unblocked fraction of the rays between stratified points of nodes a and b that count
  // (hr_ray_counts; all of them when none does), the same for (a, b) and (b, a): side 0 of the
  // pair is the lower id, the seed the unordered pair of ids. `faint`: the faint link's rays
  // (HierarchicalSettings::faint_rays), else visibility_rays.
  float visibility(int a, int b, bool faint) const;
  // Whether the faint link's rays are fewer than visibility_rays.
  bool fewer_faint_rays() const { return faint_rays_ < rays_; }

  // Calls of visibility() with rays to trace, and those answered without them: no polygon but
  // the nodes' own between them.
  long long links_tested() const { return links_tested_.total(); }
  long long unoccluded_links() const { return unoccluded_links_.total(); }

 private:
  const Hierarchy& h_;
  const PolygonBvh* bvh_;
  int kind_;
  int samples_;
  int rays_;
  int faint_rays_;
  std::optional<PairOccluders> occluders_;  // with the BVH, unless every ray is traced
  mutable SpreadCounter links_tested_, unoccluded_links_;  // under the link's lower node id
};

}  // namespace radiosity
