// Form factors and visibility of the links of one hierarchy, for the CPU hierarchical solver.
#include "solve/cpu/link_evaluator.h"

#include <algorithm>
#include <array>

#include "shared/hierarchical_link.h"
#include "shared/sampling.h"

namespace radiosity {

LinkEvaluator::LinkEvaluator(const Scene& scene, const Hierarchy& hierarchy, const PolygonBvh* bvh,
                             const SolveSettings& settings)
    : h_(hierarchy),
      bvh_(bvh),
      kind_(static_cast<int>(settings.form_factor.kind)),
      samples_(settings.form_factor.receiver_samples),
      rays_(settings.visibility_rays),
      faint_rays_(std::min(settings.hierarchical.faint_rays, settings.visibility_rays)) {
  if (bvh && settings.skip_unneeded_effects) occluders_.emplace(scene.polygons, *bvh);
}

double LinkEvaluator::form_factor(int receiver, int sender) const {
  return hr_link_form_factor(h_.corners[receiver].data(), h_.corner_count[receiver],
                             h_.normal[receiver], h_.centroid[receiver], h_.area[receiver],
                             h_.corners[sender].data(), h_.corner_count[sender], h_.normal[sender],
                             h_.centroid[sender], h_.area[sender], kind_, samples_);
}

float LinkEvaluator::visibility(int a, int b, bool faint) const {
  if (!bvh_) return 1.0f;
  const int low = std::min(a, b);
  const int high = std::max(a, b);
  links_tested_.add(low);
  std::array<glm::dvec3, kMaxPairCorners> corners;
  int corner_count = 0;
  for (int node : {low, high}) {
    for (int k = 0; k < h_.corner_count[node]; ++k) corners[corner_count++] = h_.corners[node][k];
  }
  const int skip_low = h_.surface[low], skip_high = h_.surface[high];
  Blockers blockers;
  const int count = occluders_ ? occluders_->possible_blockers(corners.data(), corner_count,
                                                               skip_low, skip_high, blockers)
                               : kMaxBlockers + 1;
  if (count == 0) {
    unoccluded_links_.add(low);
    return 1.0f;
  }
  const double tolerance =
      hr_plane_tolerance(h_.centroid[low], h_.area[low], h_.centroid[high], h_.area[high]);
  const vs_u64 seed = vs_pair_seed(static_cast<vs_u32>(low), static_cast<vs_u32>(high));
  const vs_u32 n = static_cast<vs_u32>(faint ? faint_rays_ : rays_);
  int unblocked = 0, counted = 0, unblocked_counted = 0;
  const vs_rooks rooks[2] = {vs_rook_pattern(seed, 0, n), vs_rook_pattern(seed, 1, n)};
  for (vs_u32 k = 0; k < n; ++k) {
    float u_low, v_low, u_high, v_high;
    vs_sample_pair(seed, rooks, k, n, &u_low, &v_low, &u_high, &v_high);
    const glm::dvec3 from = ff_point_on(h_.corners[low].data(), h_.corner_count[low], u_low, v_low);
    const glm::dvec3 to =
        ff_point_on(h_.corners[high].data(), h_.corner_count[high], u_high, v_high);
    const bool open = occluders_
                          ? !occluders_->blocked(from, to, skip_low, skip_high, blockers, count)
                          : !bvh_->occluded(from, to, skip_low, skip_high);
    unblocked += open;
    if (hr_ray_counts(from, h_.normal[low], h_.centroid[low], to, h_.normal[high],
                      h_.centroid[high], tolerance)) {
      ++counted;
      unblocked_counted += open;
    }
  }
  return counted > 0 ? static_cast<float>(unblocked_counted) / static_cast<float>(counted)
                     : static_cast<float>(unblocked) / static_cast<float>(n);
}

}  // namespace radiosity
