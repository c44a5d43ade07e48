// Form factors and visibility of the links of one hierarchy, for the CPU hierarchical solver.
#include "solve/cpu/link_evaluator.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "geometry/polygon_geometry.h"
#include "shared/hierarchical_link.h"
#include "shared/sampling.h"

namespace radiosity {

namespace {

// Occluder tests are widened by this fraction of the scene's bounding-box diagonal: a polygon
// that comes this close to the region between two nodes is tested with rays. Far above
// rounding, and above the slack by which the BVH grows polygons past their edges.
constexpr double kShaftSlackFraction = 1e-6;

// The BVH's traversal stack bound (median splits keep its depth below 64).
constexpr int kBoxQueryStackSize = 64;

}  // namespace

LinkEvaluator::LinkEvaluator(const Scene& scene, const Hierarchy& hierarchy, const PolygonBvh* bvh,
                             const SolveSettings& settings)
    : h_(hierarchy),
      bvh_(bvh),
      kind_(static_cast<int>(settings.form_factor.kind)),
      samples_(settings.form_factor.receiver_samples),
      rays_(settings.visibility_rays) {
  Box scene_box;
  for (const Polygon& p : scene.polygons) {
    for (const glm::dvec3& v : p.vertices) scene_box.include(v);
  }
  const double slack = kShaftSlackFraction * glm::length(scene_box.upper - scene_box.lower);
  for (const Polygon& p : scene.polygons) {
    Occluder o;
    o.normal = polygon_normal(p.vertices);
    o.offset = glm::dot(o.normal, polygon_centroid(p.vertices));
    for (const glm::dvec3& v : p.vertices) {
      o.box.include(v);
      o.thickness = std::max(o.thickness, std::abs(glm::dot(o.normal, v) - o.offset));
    }
    o.box.lower -= slack;
    o.box.upper += slack;
    o.thickness += slack;
    occluders_.push_back(o);
  }
  slack_ = slack;
}

double LinkEvaluator::form_factor(int receiver, int sender) const {
  return hr_link_form_factor(h_.corners[receiver].data(), h_.corner_count[receiver],
                             h_.normal[receiver], h_.centroid[receiver], h_.area[receiver],
                             h_.corners[sender].data(), h_.corner_count[sender], h_.normal[sender],
                             h_.centroid[sender], h_.area[sender], kind_, samples_);
}

float LinkEvaluator::visibility(int a, int b) const {
  if (!bvh_) return 1.0f;
  const int low = std::min(a, b);
  const int high = std::max(a, b);
  std::array<int, kMaxBlockers> blockers;
  const int count = possible_blockers(low, high, blockers);
  if (count == 0) return 1.0f;
  const double tolerance =
      hr_plane_tolerance(h_.centroid[low], h_.area[low], h_.centroid[high], h_.area[high]);
  const vs_u64 seed = vs_pair_seed(static_cast<vs_u32>(low), static_cast<vs_u32>(high));
  const vs_u32 n = static_cast<vs_u32>(rays_);
  int unblocked = 0, counted = 0, unblocked_counted = 0;
  const vs_rooks rooks[2] = {vs_rook_pattern(seed, 0, n), vs_rook_pattern(seed, 1, n)};
  for (vs_u32 k = 0; k < n; ++k) {
    float u_low, v_low, u_high, v_high;
    vs_sample_pair(seed, rooks, k, n, &u_low, &v_low, &u_high, &v_high);
    const glm::dvec3 from = ff_point_on(h_.corners[low].data(), h_.corner_count[low], u_low, v_low);
    const glm::dvec3 to =
        ff_point_on(h_.corners[high].data(), h_.corner_count[high], u_high, v_high);
    const bool open = !blocked(from, to, low, high, blockers, count);
    unblocked += open;
    if (hr_ray_counts(from, h_.normal[low], h_.centroid[low], to, h_.normal[high],
                      h_.centroid[high], tolerance)) {
      ++counted;
      unblocked_counted += open;
    }
  }
  return counted > 0 ? static_cast<float>(unblocked_counted) / static_cast<float>(counted)
                     : static_cast<float>(unblocked) / static_cast<float>(rays_);
}

bool LinkEvaluator::blocked(const glm::dvec3& from, const glm::dvec3& to, int a, int b,
                            std::array<int, kMaxBlockers>& candidates, int count) const {
  if (count > kMaxBlockers) return bvh_->occluded(from, to, h_.surface[a], h_.surface[b]);
  const int hit = bvh_->first_blocker(from, to, candidates.data(), count);
  if (hit < 0) return false;
  // Neighbouring rays tend to hit the same polygon: it goes first.
  std::swap(candidates[0], candidates[hit]);
  return true;
}

int LinkEvaluator::possible_blockers(int a, int b, std::array<int, kMaxBlockers>& out) const {
  std::array<glm::dvec3, 8> points;
  int count = 0;
  Box box;
  for (int node : {a, b}) {
    for (int k = 0; k < h_.corner_count[node]; ++k) {
      points[count++] = h_.corners[node][k];
      box.include(h_.corners[node][k]);
    }
  }
  const auto separates = [&](const Occluder& o) {
    int above = 0, below = 0;
    for (int k = 0; k < count; ++k) {
      const double height = glm::dot(o.normal, points[k]) - o.offset;
      above += height > o.thickness;
      below += height < -o.thickness;
    }
    return above == count || below == count;
  };
  const int skip_a = h_.surface[a];
  const int skip_b = h_.surface[b];
  const std::vector<BvhNode>& nodes = bvh_->nodes();
  const std::vector<int>& order = bvh_->primitive_order();
  int found = 0;
  std::array<int, kBoxQueryStackSize> stack;
  int depth = 0;
  if (!nodes.empty()) stack[depth++] = 0;
  while (depth > 0) {
    const int index = stack[--depth];
    const BvhNode& node = nodes[index];
    if (!box.overlaps(node.lower - slack_, node.upper + slack_)) continue;
    if (node.count == 0) {
      stack[depth++] = node.first;
      stack[depth++] = index + 1;
      continue;
    }
    for (int i = node.first; i < node.first + node.count; ++i) {
      const int p = order[i];
      if (p == skip_a || p == skip_b) continue;
      const Occluder& o = occluders_[p];
      if (!box.overlaps(o.box.lower, o.box.upper) || separates(o)) continue;
      if (found == kMaxBlockers) return kMaxBlockers + 1;
      out[found++] = p;
    }
  }
  return found;
}

}  // namespace radiosity
