// Tests of hierarchical radiosity: quadtree geometry, the oracle, push/pull, convergence to the
// fine-mesh solution, furnaces, link growth, shadow refinement, determinism and the CLI.
#include <gtest/gtest.h>

#if RADIOSITY_HAVE_IMAGES
#include <OpenImageIO/imageio.h>
#endif
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lit_cube.h"
#include "mesh/hierarchy.h"
#include "mesh/mesh.h"
#include "output/render.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "shared/hierarchical_link.h"
#include "shared/hierarchy_geometry.h"
#include "solve/cpu/hierarchical.h"
#include "solve/cpu/hierarchy_steps.h"
#include "solve/scene_form_factors.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "solve/solver.h"
#include "util/input_error.h"
#include "util/numbers.h"

namespace radiosity {
namespace {

namespace fs = std::filesystem;

Scene scene_file(const std::string& name) {
  return load_obj(std::string(RADIOSITY_SCENES_DIR) + "/" + name);
}

SolveSettings hierarchical_settings(double eps, double min_area = kDefaultMinAreaFraction) {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.tolerance = 1e-6;
  settings.hierarchical.eps = eps;
  settings.hierarchical.min_area = min_area;
  return settings;
}

// sum A B over the elements, per channel.
glm::dvec3 power_of(const Mesh& mesh, const std::vector<glm::dvec3>& b) {
  glm::dvec3 sum(0.0);
  for (size_t i = 0; i < mesh.elements.size(); ++i) sum += mesh.elements[i].area * b[i];
  return sum;
}

bool contains(const Mesh& mesh, const Element& e, const glm::dvec3& point) {
  const double tolerance = 1e-9 * std::sqrt(e.area);
  for (int k = 0; k < e.corner_count; ++k) {
    const glm::dvec3 a = mesh.corner(e, k);
    const glm::dvec3 b = mesh.corner(e, (k + 1) % e.corner_count);
    if (glm::dot(glm::cross(b - a, point - a), e.normal) < -tolerance * glm::length(b - a)) {
      return false;
    }
  }
  return true;
}

// The relative L1 distance of a piecewise-constant solution from a reference on another mesh,
// sampled at the reference's element centroids: sum A |B - B_ref| / sum A B_ref (channel sums).
double l1_error(const Mesh& mesh, const std::vector<glm::dvec3>& b, const Mesh& reference,
                const std::vector<glm::dvec3>& b_reference) {
  double error = 0.0, total = 0.0;
  for (size_t i = 0; i < reference.elements.size(); ++i) {
    const Element& r = reference.elements[i];
    size_t found = mesh.elements.size();
    for (size_t j = 0; j < mesh.elements.size() && found == mesh.elements.size(); ++j) {
      const Element& e = mesh.elements[j];
      if (e.surface == r.surface && contains(mesh, e, r.centroid)) found = j;
    }
    EXPECT_LT(found, mesh.elements.size()) << "no leaf holds reference element " << i;
    if (found == mesh.elements.size()) return INFINITY;
    for (int c = 0; c < 3; ++c) error += r.area * std::abs(b[found][c] - b_reference[i][c]);
    total += r.area * channel_sum(b_reference[i]);
  }
  return error / total;
}

// The leaves rebuilt from the roots and the first-child array alone (what a device hands back)
// are the leaves of the hierarchy itself, bit for bit, in the same order.
TEST(HierarchyGeometry, LeavesFromTheTreeAloneMatchTheHierarchy) {
  Scene scene = scene_file("thesis-box.obj");
  // Triangles among the quads: one, and a pentagon that becomes a fan of three.
  scene.polygons.push_back({{{0, 0, 5}, {1, 0, 5}, {0, 1, 5}}, 0, 0});
  scene.polygons.push_back({{{0, 0, 6}, {2, 0, 6}, {3, 1, 6}, {1, 3, 6}, {-1, 1, 6}}, 0, 0});
  const Hierarchy roots(scene);
  ASSERT_TRUE(std::count(roots.corner_count.begin(), roots.corner_count.end(), 3) == 4);
  Hierarchy h = roots;
  // Splits in an order that is not id order: each round splits every other node from the end
  // that is a leaf; enough rounds for leaf_mesh to share the tree among several threads.
  for (int round = 0; round < 13; ++round) {
    const int size = static_cast<int>(h.size());
    for (int n = size - 1; n >= 0; n -= 2) {
      if (h.is_leaf(n)) h.split(n);
    }
  }
  ASSERT_GT(h.size(), 3 * kLeafMeshNodesPerThread);
  const Mesh expected = leaf_mesh(h);
  // One thread; three, sharing the subtrees of at most their share of the nodes; and more than
  // the nodes give work.
  for (int threads : {1, 3, 64}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    const Mesh actual = leaf_mesh(roots, h.first_child, threads);
    ASSERT_EQ(actual.elements.size(), expected.elements.size());
    ASSERT_EQ(actual.vertices, expected.vertices);
    for (size_t i = 0; i < expected.elements.size(); ++i) {
      const Element& a = actual.elements[i];
      const Element& e = expected.elements[i];
      ASSERT_EQ(a.surface, e.surface) << i;
      ASSERT_EQ(a.corner_count, e.corner_count) << i;
      ASSERT_EQ(a.corners, e.corners) << i;
      ASSERT_EQ(a.centroid, e.centroid) << i;
      ASSERT_EQ(a.normal, e.normal) << i;
      ASSERT_EQ(a.area, e.area) << i;
    }
  }
  // A tree whose children would lie past its end is refused, not read beyond it.
  std::vector<int> broken = h.first_child;
  broken[0] = static_cast<int>(broken.size()) - 2;
  EXPECT_THROW(leaf_mesh(roots, broken, 1), std::logic_error);
}

TEST(HierarchyGeometry, ChildrenTileTheParent) {
  const glm::dvec3 quad[4] = {{0, 0, 0}, {2, 0, 0}, {2.5, 1, 0}, {-0.5, 1.5, 0}};
  const glm::dvec3 triangle[3] = {{0, 0, 0}, {3, 0, 1}, {1, 2, 0}};
  for (int count : {3, 4}) {
    const glm::dvec3* corners = count == 4 ? quad : triangle;
    const double area = hr_area(corners, count);
    double child_area = 0.0;
    glm::dvec3 moment(0.0);
    for (int child = 0; child < HR_CHILD_COUNT; ++child) {
      glm::dvec3 c[4] = {};
      hr_child_corners(corners, count, child, c);
      const double a = hr_area(c, count);
      child_area += a;
      moment += a * hr_centroid(c, count);
      // Same orientation as the parent.
      const glm::dvec3 n = glm::cross(c[1] - c[0], c[2] - c[0]);
      EXPECT_GT(glm::dot(n, glm::cross(corners[1] - corners[0], corners[2] - corners[0])), 0.0);
    }
    EXPECT_NEAR(child_area, area, 1e-12 * area) << count << " corners";
    const glm::dvec3 centroid = hr_centroid(corners, count);
    EXPECT_NEAR(glm::length(moment / child_area - centroid), 0.0, 1e-12) << count << " corners";
  }
  EXPECT_NEAR(hr_area(triangle, 3), 0.5 * glm::length(glm::cross(triangle[1], triangle[2])), 1e-12);
}

TEST(HierarchicalOracle, RefinesBySplittingTheRightSide) {
  const double eps = 1.0, shadow_eps = 0.1;
  // B F A = 0.5 <= eps: kept when fully visible, refined when partly occluded.
  EXPECT_EQ(hr_refine(1.0, 0, 0.5, 1.0, 1.0, 1.0, 1, 1, eps, shadow_eps), HR_KEEP);
  EXPECT_EQ(hr_refine(1.0, 0, 0.5, 0.5, 1.0, 1.0, 1, 1, eps, shadow_eps), HR_SPLIT_RECEIVER);
  EXPECT_EQ(hr_refine(1.0, 0, 0.05, 0.5, 1.0, 1.0, 1, 1, eps, shadow_eps), HR_KEEP);
  // The larger side splits; a link from an emitter the receiver sees small splits its receiver,
  // one from an emitter that fills its view the larger side.
  const double small = 0.5 * HR_EMITTER_RULE_FORM_FACTOR;
  EXPECT_EQ(hr_refine(10.0, 0, 0.5, 1.0, 1.0, 4.0, 1, 1, eps, shadow_eps), HR_SPLIT_SENDER);
  EXPECT_EQ(hr_refine(10.0, 0, 0.5, 1.0, 4.0, 1.0, 1, 1, eps, shadow_eps), HR_SPLIT_RECEIVER);
  EXPECT_EQ(hr_refine(1000.0, 1, small, 1.0, 1.0, 4.0, 1, 1, eps, shadow_eps), HR_SPLIT_RECEIVER);
  EXPECT_EQ(hr_refine(10.0, 1, 0.5, 1.0, 1.0, 4.0, 1, 1, eps, shadow_eps), HR_SPLIT_SENDER);
  // The other side when the chosen one may not split; neither at the limits.
  EXPECT_EQ(hr_refine(1000.0, 1, small, 1.0, 1.0, 4.0, 0, 1, eps, shadow_eps), HR_SPLIT_SENDER);
  EXPECT_EQ(hr_refine(10.0, 0, 0.5, 1.0, 1.0, 4.0, 0, 0, eps, shadow_eps), HR_KEEP);
  // A fully occluded link carries nothing but counts for its F: refined as a visible one, above
  // eps (not shadow_eps) and by the same rule, so a V of 0 or 1/16 splits the same side.
  EXPECT_EQ(hr_refine(100.0, 0, 0.5, 0.0, 1.0, 4.0, 1, 1, eps, shadow_eps), HR_SPLIT_SENDER);
  EXPECT_EQ(hr_refine(100.0, 0, 0.5, 1.0 / 16, 1.0, 4.0, 1, 1, eps, shadow_eps), HR_SPLIT_SENDER);
  EXPECT_EQ(hr_refine(1000.0, 1, small, 0.0, 1.0, 4.0, 1, 1, eps, shadow_eps), HR_SPLIT_RECEIVER);
  EXPECT_EQ(hr_refine(1.0, 0, 0.5, 0.0, 1.0, 1.0, 1, 1, eps, shadow_eps), HR_KEEP);
  // Above both thresholds the decision does not depend on V (no rays needed).
  for (const double v : {0.0, 0.25, 1.0}) {
    EXPECT_EQ(hr_refine(100.0, 0, 0.5, v, 4.0, 1.0, 1, 1, eps, shadow_eps), HR_SPLIT_RECEIVER);
  }
  EXPECT_TRUE(hr_refined_whatever_visibility(100.0, 0.5, 4.0, 1, 1, eps, shadow_eps));
  EXPECT_FALSE(hr_refined_whatever_visibility(1.0, 0.5, 1.0, 1, 1, eps, shadow_eps));
  EXPECT_FALSE(hr_refined_whatever_visibility(100.0, 0.5, 4.0, 0, 0, eps, shadow_eps));
  EXPECT_TRUE(hr_may_split(0, 4.0, 9, 1.0));
  EXPECT_FALSE(hr_may_split(0, 3.9, 9, 1.0));
  EXPECT_FALSE(hr_may_split(9, 100.0, 9, 1.0));
}

// The radiated power the thresholds scale with keeps 8 significant bits: within 1/256 of the
// power, exact where 8 bits hold it, monotone, and the same for the power rounded to float (as
// the device sums it) unless that lies within float rounding of a boundary between two values.
TEST(HierarchicalOracle, ThresholdPowerKeepsEightBits) {
  EXPECT_EQ(hr_threshold_power(37.3), 37.25);
  EXPECT_EQ(hr_threshold_power(1.0), 1.0);
  EXPECT_EQ(hr_threshold_power(0.0), 0.0);
  EXPECT_EQ(hr_threshold_power(255.0 / 256.0 * 1024.0), 255.0 / 256.0 * 1024.0);
  double previous = 0.0;
  int near_boundary = 0, steps = 0;
  for (double power = 1e-30; power < 1e30; power *= 1.0007, ++steps) {
    const double rounded = hr_threshold_power(power);
    ASSERT_LE(std::abs(rounded - power), power / 256.0) << power;
    ASSERT_GE(rounded, previous) << power;
    previous = rounded;
    int exponent;
    const double scaled = std::frexp(power, &exponent) * 256.0;
    if (std::abs(scaled - std::floor(scaled) - 0.5) < 1e-4) {
      ++near_boundary;
      continue;
    }
    ASSERT_EQ(hr_threshold_power(double(static_cast<float>(power))), rounded) << power;
  }
  EXPECT_LT(near_boundary, steps / 1000);
}

TEST(HierarchicalPushPull, NormalizationScalesInheritedLinksToTheSceneFormFactorWithinItsClamp) {
  // Scene 1, own links 0.2: the inherited ones must add up to 0.8.
  EXPECT_DOUBLE_EQ(hr_link_normalization(1.0, 0.2, 1.0), 0.8);
  EXPECT_DOUBLE_EQ(hr_link_normalization(0.5, 0.2, 0.2), 1.5);
  EXPECT_DOUBLE_EQ(hr_link_normalization(1.0, 0.0, 0.1), HR_MAX_NORMALIZATION);
  EXPECT_DOUBLE_EQ(hr_link_normalization(0.1, 0.0, 1.0), 0.1);
  // Own links that see the scene's total or more leave nothing to the inherited ones.
  EXPECT_DOUBLE_EQ(hr_link_normalization(0.5, 0.5, 0.3), 0.0);
  EXPECT_DOUBLE_EQ(hr_link_normalization(0.5, 0.6, 0.3), 0.0);
  // Nothing inherited: nothing to scale.
  EXPECT_DOUBLE_EQ(hr_link_normalization(0.5, 0.1, 0.0), 1.0);
}

// A leaf's own links count as they are, what it inherits scaled to the rest of its scene form
// factor.
TEST(HierarchicalPushPull, LeavesGatherTheirSceneFormFactorAndPullTheirAmbientGain) {
  Hierarchy h(scene_file("thesis-box.obj"));
  h.split(0);
  h.split(h.first_child[0] + 1);
  for (size_t n = 0; n < h.size(); ++n) {
    h.gathered[n] = glm::dvec3(0.1 + 0.1 * (n % 3), 0.2, 0.05 * (n % 4));
    h.linked_form_factor[n] = 0.1 + 0.05 * (n % 5);
    h.linked_visible_form_factor[n] = 0.6 * h.linked_form_factor[n];
    h.scene_form_factor[n] = 0.9 - 0.02 * (n % 7);
    h.radiosity[n] = glm::dvec3(0.25);
    h.column_sum[n] = 0.05 + 0.03 * (n % 4);
    h.sent_scale[n] = 0.8 + 0.1 * (n % 3);
  }
  // One leaf whose links fall far short of what it sees: clamped.
  const int clamped = h.first_child[h.first_child[0] + 1] + 3;
  h.scene_form_factor[clamped] = 50.0;
  const Hierarchy before = h;
  const PushPullSums sums = push_pull(h);

  PushPullSums expected;
  for (size_t n = 0; n < h.size(); ++n) {
    const int node = static_cast<int>(n);
    if (!h.is_leaf(node)) continue;
    glm::dvec3 inherited(0.0);
    double linked = 0.0, linked_visible = 0.0;
    for (int a = h.parent[node]; a >= 0; a = h.parent[a]) {
      inherited += before.gathered[a];
      linked += before.linked_form_factor[a];
      linked_visible += before.linked_visible_form_factor[a];
    }
    // A root that was not split inherits nothing: its inherited scale 1, its own links scaled
    // to its scene instead.
    const double scale =
        linked > 0.0
            ? std::clamp((before.scene_form_factor[n] - before.linked_form_factor[n]) / linked,
                         0.0, HR_MAX_NORMALIZATION)
            : 1.0;
    const double own =
        linked > 0.0 ? 1.0
                     : std::clamp(before.scene_form_factor[n] / before.linked_form_factor[n],
                                  1.0 / HR_MAX_NORMALIZATION, HR_MAX_NORMALIZATION);
    if (node == clamped) {
      ASSERT_EQ(scale, HR_MAX_NORMALIZATION);
    }
    const glm::dvec3 b = h.emission[n] + own * before.gathered[n] + scale * inherited;
    const glm::dvec3 gain =
        h.reflectance[n] * (own * before.linked_visible_form_factor[n] + scale * linked_visible);
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(h.radiosity[n][c], b[c], 1e-12) << n;
      ASSERT_NEAR(h.ambient_gain[n][c], gain[c], 1e-12) << n;
    }
    // It sends t B, t half the way (in ratio) from its last t to what its column asks for.
    double column = 0.0;
    for (int a = node; a >= 0; a = h.parent[a]) column += before.column_sum[a];
    const double wanted = std::clamp(before.scene_form_factor[n] / column,
                                     1.0 / HR_MAX_NORMALIZATION, HR_MAX_NORMALIZATION);
    const double t = std::sqrt(before.sent_scale[n] * wanted);
    ASSERT_NEAR(h.sent_scale[n], t, 1e-12) << n;
    ASSERT_EQ(h.row_scale[n], scale) << n;
    ASSERT_EQ(h.own_scale[n], own) << n;
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(h.sent[n][c], t * b[c], 1e-12) << n;
      ASSERT_NEAR(h.sent_gain[n][c], t * gain[c], 1e-12) << n;
    }
    const glm::dvec3 step = b - before.radiosity[n];
    expected.change += h.area[n] * channel_sum(glm::abs(step));
    expected.step_power += h.area[n] * step;
    expected.escape += h.area[n] * (1.0 - gain);
    expected.area += h.area[n];
  }
  EXPECT_NEAR(sums.change, expected.change, 1e-12 * expected.change);
  EXPECT_NEAR(sums.area, expected.area, 1e-12 * expected.area);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(sums.step_power[c], expected.step_power[c], 1e-12 * sums.area);
    EXPECT_NEAR(sums.escape[c], expected.escape[c], 1e-12 * sums.area);
  }
  // Interior nodes hold their children's area-weighted means, so the ambient step keeps them so.
  const glm::dvec3 scale = add_ambient_step(h, sums);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(scale[c], sums.step_power[c] / sums.escape[c], 1e-12 * std::abs(scale[c]));
  }
  for (size_t n = 0; n < h.size(); ++n) {
    const int first = h.first_child[n];
    if (first < 0) continue;
    glm::dvec3 power(0.0), gain(0.0), sent(0.0), sent_gain(0.0);
    double sent_scale = 0.0, row_scale = 0.0;
    for (int c = first; c < first + HR_CHILD_COUNT; ++c) {
      power += h.area[c] * h.radiosity[c];
      gain += h.area[c] * h.ambient_gain[c];
      sent += h.area[c] * h.sent[c];
      sent_gain += h.area[c] * h.sent_gain[c];
      sent_scale += h.area[c] * h.sent_scale[c];
      row_scale += h.area[c] * h.row_scale[c];
    }
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(h.radiosity[n][c], power[c] / h.area[n], 1e-12) << n;
      ASSERT_NEAR(h.ambient_gain[n][c], gain[c] / h.area[n], 1e-12) << n;
      ASSERT_NEAR(h.sent[n][c], sent[c] / h.area[n], 1e-12) << n;
      ASSERT_NEAR(h.sent_gain[n][c], sent_gain[c] / h.area[n], 1e-12) << n;
    }
    ASSERT_NEAR(h.sent_scale[n], sent_scale / h.area[n], 1e-12) << n;
    ASSERT_NEAR(h.row_scale[n], row_scale / h.area[n], 1e-12) << n;
  }
  // Without balancing the columns, every leaf keeps its last t.
  Hierarchy kept = before;
  push_pull(kept, false);
  for (size_t n = 0; n < h.size(); ++n) {
    if (kept.is_leaf(static_cast<int>(n))) {
      ASSERT_EQ(kept.sent_scale[n], before.sent_scale[n]);
    }
  }
}

TEST(HierarchicalPushPull, ColumnSumsWeighTheLinksByTheirReceiversRowScales) {
  Hierarchy h(scene_file("thesis-box.obj"));
  h.split(0);
  const int leaf = h.first_child[0] + 2;
  h.row_scale[0] = 1.25;    // an interior receiver: its leaves' mean row scale
  h.row_scale[leaf] = 0.5;  // a leaf receives through its own links unscaled
  h.links[0] = {{2, 0.5f, 0.2}, {3, 1.0f, 0.1}};
  h.links[leaf] = {{2, 0.0f, 0.3}};
  h.links[1] = {{h.first_child[0], 1.0f, 0.05}};
  h.column_sum.assign(h.size(), 7.0);  // left over from before: replaced
  sum_columns(h, 2);
  // Unoccluded F: a fully occluded link sends as far as it would see.
  EXPECT_NEAR(h.column_sum[2], (h.area[0] * 1.25 * 0.2 + h.area[leaf] * 0.3) / h.area[2], 1e-12);
  EXPECT_NEAR(h.column_sum[3], h.area[0] * 1.25 * 0.1 / h.area[3], 1e-12);
  EXPECT_NEAR(h.column_sum[h.first_child[0]], h.area[1] * 0.05 / h.area[h.first_child[0]], 1e-12);
  EXPECT_EQ(h.column_sum[0], 0.0);
  EXPECT_EQ(h.column_sum[leaf], 0.0);
}

TEST(HierarchicalPushPull, SceneFormFactorOfAClosedRoomIsOne) {
  Hierarchy h(scene_file("furnace-cube.obj"));
  h.split(2);
  h.split(h.first_child[2]);
  // Leaves only (poisoned first): the split nodes keep what they had.
  std::fill(h.scene_form_factor.begin(), h.scene_form_factor.end(), -7.0);
  set_scene_form_factors(h, 0, 1, 2);
  for (size_t n = 0; n < h.size(); ++n) {
    ASSERT_NEAR(h.scene_form_factor[n], h.is_leaf(static_cast<int>(n)) ? 1.0 : -7.0, 1e-12) << n;
  }
  // Averaged over 3 x 3 samples of each node, still every direction is some wall.
  set_scene_form_factors(h, 0, 3, 2);
  for (size_t n = 0; n < h.size(); ++n) {
    ASSERT_NEAR(h.scene_form_factor[n], h.is_leaf(static_cast<int>(n)) ? 1.0 : -7.0, 1e-12) << n;
  }
}

TEST(HierarchicalPushPull, ConservesPowerAndPushesGatheredLightDown) {
  Hierarchy h(scene_file("thesis-box.obj"));
  // A few levels on some roots, unevenly.
  h.split(0);
  h.split(h.first_child[0] + 2);
  h.split(h.first_child[h.first_child[0] + 2]);
  h.split(3);
  for (size_t n = 0; n < h.size(); ++n) {
    h.gathered[n] = glm::dvec3(0.1 * (n % 5), 0.05 * (n % 3), 0.2);
    h.radiosity[n] = glm::dvec3(0.3 * (n % 2));
  }
  const std::vector<glm::dvec3> gathered = h.gathered;
  const std::vector<glm::dvec3> before = h.radiosity;
  const double change = push_pull(h).change;

  double expected_change = 0.0;
  glm::dvec3 leaf_power(0.0), root_power(0.0);
  for (size_t n = 0; n < h.size(); ++n) {
    const int node = static_cast<int>(n);
    if (node < h.root_count) root_power += h.area[n] * h.radiosity[n];
    if (!h.is_leaf(node)) continue;
    glm::dvec3 from_above(0.0);
    for (int a = node; a >= 0; a = h.parent[a]) from_above += gathered[a];
    const glm::dvec3 expected = h.emission[n] + from_above;
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(h.radiosity[n][c], expected[c], 1e-12) << n;
    leaf_power += h.area[n] * h.radiosity[n];
    expected_change += h.area[n] * channel_sum(glm::abs(h.radiosity[n] - before[n]));
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(leaf_power[c], root_power[c], 1e-12 * leaf_power[c]) << "channel " << c;
  }
  EXPECT_NEAR(change, expected_change, 1e-12 * expected_change);
}

TEST(HierarchicalPushPull, GatherSumsOverOwnLinks) {
  Hierarchy h(scene_file("thesis-box.obj"));
  // What the senders send: their column scale times B, and the scale.
  h.sent[1] = glm::dvec3(2.0, 4.0, 6.0);
  h.sent[2] = glm::dvec3(1.0);
  h.sent[3] = glm::dvec3(7.0);
  h.sent_scale[1] = 1.5;
  h.sent_scale[3] = 0.5;
  h.radiosity[1] = glm::dvec3(100.0);  // gather reads what is sent, not B
  h.links[0] = {{1, 0.5f, 0.25}, {2, 1.0f, 0.1}, {3, 0.0f, 0.05}};
  gather(h, 2);
  const glm::dvec3 expected = h.reflectance[0] * (0.125 * h.sent[1] + 0.1 * h.sent[2]);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(h.gathered[0][c], expected[c], 1e-15);
  // The fully occluded link brings no light but counts in the unoccluded sum; each F is seen
  // through its sender's column scale.
  EXPECT_NEAR(h.linked_form_factor[0], 0.25 * 1.5 + 0.1 + 0.05 * 0.5, 1e-15);
  EXPECT_NEAR(h.linked_visible_form_factor[0], 0.125 * 1.5 + 0.1, 1e-15);
  EXPECT_EQ(h.gathered[1], glm::dvec3(0.0));
  EXPECT_EQ(h.linked_form_factor[1], 0.0);
}

TEST(HierarchicalConvergence, ApproachesTheFineMeshSolutionAsEpsShrinks) {
  // The thesis's box: its two lights hang off their walls and shadow them, so visibility is on.
  const Scene scene = scene_file("thesis-box.obj");
  const Mesh fine = build_mesh(scene, 1.0 / 16.0);
  SolveSettings jacobi;
  jacobi.method = Method::jacobi;
  jacobi.tolerance = 1e-7;
  const Solution reference = solve(scene, fine, jacobi);
  ASSERT_TRUE(reference.converged);

  std::vector<double> errors;
  for (double eps : {1e-2, 1e-3, 1e-4}) {
    const HierarchicalResult hr = solve_hierarchical(scene, hierarchical_settings(eps));
    ASSERT_TRUE(hr.solution.converged) << eps;
    errors.push_back(l1_error(hr.leaves, hr.solution.radiosity, fine, reference.radiosity));
    std::printf("eps %g: %lld leaves, %lld links, L1 error %.4f\n", eps, hr.stats.leaves,
                hr.solution.links, errors.back());
  }
  for (size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i], errors[i - 1]) << i;
  EXPECT_LT(errors.back(), 0.5 * errors.front());
  EXPECT_LT(errors.back(), 0.025);
}

// The Cornell box rendered at 64x64 from its scene's camera, against the path tracer's tile
// means (tests/data/cornell-box-pathtraced-tiles.txt, which says how they were made): the mean
// relative error over the lit 8x8-pixel tiles. The independent reference takes what the
// hierarchy gets wrong at every eps (before the leaves' normalization and column balance the
// error stopped falling, CHANGELOG.md).
double cornell_box_tile_error(const HierarchicalResult& hr, const Camera& camera) {
  constexpr int kSize = 64, kTile = 8, kTiles = kSize / kTile;
  std::ifstream file(std::string(RADIOSITY_TEST_DATA_DIR) + "/cornell-box-pathtraced-tiles.txt");
  std::vector<double> reference;
  for (std::string line; std::getline(file, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    for (double value; row >> value;) reference.push_back(value);
  }
  EXPECT_EQ(reference.size(), static_cast<size_t>(kTiles * kTiles));
  RenderOptions options;
  options.width = options.height = kSize;
  options.camera = camera;
  const Image image = render(hr.leaves, hr.solution.radiosity, options);
  double reference_mean = 0.0;
  for (double value : reference) reference_mean += value / reference.size();
  double error = 0.0;
  int lit = 0;
  for (int t = 0; t < kTiles * kTiles && t < static_cast<int>(reference.size()); ++t) {
    if (reference[t] <= 0.05 * reference_mean) continue;
    double luminance = 0.0;
    for (int y = 0; y < kTile; ++y) {
      for (int x = 0; x < kTile; ++x) {
        const float* p =
            &image.rgb[3 * ((t / kTiles * kTile + y) * kSize + t % kTiles * kTile + x)];
        luminance += (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]) / (kTile * kTile);
      }
    }
    error += std::abs(luminance - reference[t]) / reference[t];
    ++lit;
  }
  return lit > 0 ? error / lit : 1.0;
}

TEST(HierarchicalConvergence, CornellBoxApproachesThePathTracerAsEpsShrinks) {
  const LoadedScene loaded = load_scene(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.json");
  ASSERT_TRUE(loaded.scene.camera.has_value());
  std::vector<double> errors;
  for (double eps : {1e-3, 1e-4, 1e-5}) {
    SolveSettings settings;
    settings.method = Method::hierarchical;
    settings.hierarchical.eps = eps;
    const HierarchicalResult hr = solve_hierarchical(loaded.scene, settings);
    ASSERT_TRUE(hr.solution.converged) << eps;
    errors.push_back(cornell_box_tile_error(hr, *loaded.scene.camera));
    std::printf("eps %g: %lld leaves, mean tile error %.4f\n", eps, hr.stats.leaves, errors.back());
  }
  // Measured: 6.7%, 4.4%, 4.0%.
  for (size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i], errors[i - 1]) << i;
  EXPECT_LT(errors.back(), 0.045);
}

TEST(HierarchicalFurnace, UniformEmissionGivesEOverOneMinusRho) {
  // Six faces emitting E = 1 with rho = 0.5: B = E / (1 - rho) = 2 everywhere.
  const Scene scene = scene_file("furnace-cube.obj");
  const HierarchicalResult hr = solve_hierarchical(scene, hierarchical_settings(1e-4));
  EXPECT_TRUE(hr.solution.converged);
  EXPECT_GT(hr.stats.leaves, 6);
  const glm::dvec3 power = power_of(hr.leaves, hr.solution.radiosity);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(power[c], 6.0 * 2.0, 1e-5 * 12.0) << "channel " << c;
  // A leaf also gathers through its ancestors' links, whose F was taken at their centroids; the
  // normalization makes them add up to the 1 the leaf sees, so uniform light is exact to 1e-5
  // (its own links, unscaled, sum to its scene form factor within their quadrature).
  for (const glm::dvec3& b : hr.solution.radiosity) ASSERT_NEAR(b.x, 2.0, 2.0 * 1e-5);
}

// The lit cube's emission here: a different power per channel.
const glm::dvec3 kLampEmission(1.0, 2.0, 3.0);

TEST(HierarchicalFurnace, BrightRoomsConvergeInFewIterationsAndKeepTheirPower) {
  // Default settings (tolerance 1e-4, the default cap). Without the leaves' normalization and
  // column balance the power came out +1.9% at rho 0.8 and +29% at rho 0.99, and without the
  // ambient step rho 0.99 took 1,094 iterations (991b959).
  struct Case {
    double rho, power_tolerance;
    int most_iterations;
  };
  for (const Case& c : {Case{0.8, 0.001, 15}, Case{0.95, 0.001, 15}}) {
    SolveSettings settings;
    settings.method = Method::hierarchical;
    const HierarchicalResult hr = solve_hierarchical(lit_cube(c.rho, kLampEmission), settings);
    EXPECT_TRUE(hr.solution.converged) << c.rho;
    EXPECT_LE(hr.solution.iterations, c.most_iterations) << c.rho;
    const glm::dvec3 power = power_of(hr.leaves, hr.solution.radiosity);
    for (int k = 0; k < 3; ++k) {
      const double expected = (k + 1.0) / (1.0 - c.rho);
      EXPECT_NEAR(power[k], expected, c.power_tolerance * expected) << c.rho << " channel " << k;
    }
    std::printf("rho %g: %d iterations, %lld leaves, power %+.3f%%\n", c.rho,
                hr.solution.iterations, hr.stats.leaves, 100.0 * (power.x * (1.0 - c.rho) - 1.0));
  }
}

TEST(HierarchicalFurnace, OneEmittingFaceConservesPower) {
  const Scene scene = lit_cube(0.5, kLampEmission);
  const HierarchicalResult hr = solve_hierarchical(scene, hierarchical_settings(1e-4));
  EXPECT_TRUE(hr.solution.converged);
  const glm::dvec3 power = power_of(hr.leaves, hr.solution.radiosity);
  const glm::dvec3 expected = kLampEmission / (1 - 0.5);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(power[c], expected[c], 0.002 * expected[c]) << "channel " << c;
  }
}

TEST(HierarchicalLinks, GrowNoFasterThanTheLeaves) {
  // At one eps, smaller minimum areas give more leaves. Links grow at most in proportion
  // (HSA91: O(n) links for n leaves), not with the square as the pairs of a uniform mesh do:
  // once eps rather than the minimum area stops refinement, new leaves come with few links.
  const Scene scene = scene_file("thesis-box.obj");
  std::vector<double> leaves, links;
  for (double min_area : {1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5}) {
    const HierarchicalResult hr = solve_hierarchical(scene, hierarchical_settings(1e-4, min_area));
    leaves.push_back(static_cast<double>(hr.stats.leaves));
    links.push_back(static_cast<double>(hr.solution.links));
  }
  // Least-squares fits: links = a leaves + b, and log links = k log leaves + c.
  const auto fit = [](const std::vector<double>& x, const std::vector<double>& y) {
    const double n = static_cast<double>(x.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      sx += x[i];
      sy += y[i];
      sxx += x[i] * x[i];
      sxy += x[i] * y[i];
    }
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    return std::make_pair(slope, (sy - slope * sx) / n);
  };
  std::vector<double> log_leaves, log_links;
  for (size_t i = 0; i < leaves.size(); ++i) {
    log_leaves.push_back(std::log(leaves[i]));
    log_links.push_back(std::log(links[i]));
    std::printf("%8.0f leaves %8.0f links (%.1f per leaf)\n", leaves[i], links[i],
                links[i] / leaves[i]);
  }
  const auto [a, b] = fit(leaves, links);
  const double exponent = fit(log_leaves, log_links).first;
  std::printf("fit: links = %.2f * leaves + %.0f; links ~ leaves^%.2f\n", a, b, exponent);
  EXPECT_GT(leaves.back(), 50 * leaves.front());
  EXPECT_LT(exponent, 1.0);
  for (size_t i = 0; i < leaves.size(); ++i) {
    EXPECT_LT(links[i] / leaves[i], 2.0 * links.front() / leaves.front()) << leaves[i];
  }
}

TEST(HierarchicalVisibility, ShadowEdgesGetFinerLeaves) {
  // occluder.obj: a 1 x 1 light 3 above the floor, a 1 x 1 occluder halfway. The umbra is
  // |x|, |z| < 0.5 on the floor, the penumbra reaches out to 1.5, beyond is full light.
  const Scene scene = scene_file("occluder.obj");
  constexpr int kFloor = 0;
  const auto mean_area = [&](const HierarchicalResult& hr, double from, double to) {
    double area = 0.0;
    int count = 0;
    for (const Element& e : hr.leaves.elements) {
      const double r = std::max(std::abs(e.centroid.x), std::abs(e.centroid.z));
      if (e.surface == kFloor && r > from && r < to) {
        area += e.area;
        ++count;
      }
    }
    EXPECT_GT(count, 0);
    return area / count;
  };
  const HierarchicalResult shadowed = solve_hierarchical(scene, hierarchical_settings(1e-3));
  const double penumbra = mean_area(shadowed, 0.6, 1.4);
  const double lit = mean_area(shadowed, 1.6, 2.4);
  std::printf("mean floor leaf: %.5f in the penumbra, %.5f in full light\n", penumbra, lit);
  EXPECT_LT(penumbra, 0.25 * lit);

  SolveSettings unoccluded_settings = hierarchical_settings(1e-3);
  unoccluded_settings.visibility_rays = 0;
  const HierarchicalResult unoccluded = solve_hierarchical(scene, unoccluded_settings);
  // Without visibility the same region refines like its neighbours.
  EXPECT_GT(mean_area(unoccluded, 0.6, 1.4), 2.0 * penumbra);
  EXPECT_GT(shadowed.stats.leaves, unoccluded.stats.leaves);
}

TEST(HierarchicalDeterminism, RunsRepeatBitForBit) {
  const Scene scene = scene_file("occluder.obj");
  SolveSettings settings = hierarchical_settings(1e-3);
  const HierarchicalResult first = solve_hierarchical(scene, settings);
  const HierarchicalResult second = solve_hierarchical(scene, settings);
  settings.threads = 1;
  const HierarchicalResult one_thread = solve_hierarchical(scene, settings);
  for (const HierarchicalResult* other : {&second, &one_thread}) {
    ASSERT_EQ(first.leaves.elements.size(), other->leaves.elements.size());
    EXPECT_EQ(first.solution.links, other->solution.links);
    EXPECT_EQ(first.solution.iterations, other->solution.iterations);
    for (size_t i = 0; i < first.leaves.elements.size(); ++i) {
      ASSERT_EQ(first.leaves.elements[i].centroid, other->leaves.elements[i].centroid) << i;
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(first.solution.radiosity[i][c], other->solution.radiosity[i][c]) << i;
      }
    }
  }
}

TEST(HierarchicalSolve, ReportsSkippedVisibilityAndStatistics) {
  const HierarchicalResult convex =
      solve_hierarchical(scene_file("furnace-cube.obj"), hierarchical_settings(1e-3));
  // No rays in the convex cube, and no clusters for its 6 roots.
  ASSERT_EQ(convex.solution.skipped.size(), 2u);
  EXPECT_EQ(convex.solution.skipped[0].effect, "visibility");
  EXPECT_EQ(convex.solution.skipped[1].effect, "clustering");

  const HierarchicalResult hr =
      solve_hierarchical(scene_file("occluder.obj"), hierarchical_settings(1e-3));
  for (const SkippedEffect& skipped : hr.solution.skipped) {
    EXPECT_NE(skipped.effect, "visibility");  // the scene's occluder needs rays
  }
  EXPECT_EQ(hr.stats.leaves, static_cast<long long>(hr.leaves.elements.size()));
  EXPECT_GT(hr.stats.nodes, hr.stats.leaves);
  EXPECT_GT(hr.stats.depth, 0);
  ASSERT_EQ(hr.stats.iterations.size(), static_cast<size_t>(hr.solution.iterations));
  EXPECT_GT(hr.stats.iterations.front().links_added, 0);
  EXPECT_EQ(hr.stats.iterations.back().links, hr.solution.links);
  EXPECT_EQ(hr.stats.iterations.back().leaves, hr.stats.leaves);
}

class HierarchicalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("radiosity_hierarchical_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The exit code of the radiosity binary run with `args`; stderr goes to err.txt.
  int run(const std::string& args) {
    const std::string command = std::string(RADIOSITY_BINARY) + " " + args + " > " +
                                (dir_ / "out.txt").string() + " 2> " + (dir_ / "err.txt").string() +
                                " < /dev/null";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string read(const std::string& name) {
    std::ifstream in(dir_ / name);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }

  fs::path dir_;
};

TEST_F(HierarchicalCli, WritesTheHierarchyToTheReport) {
  const std::string scene = std::string(RADIOSITY_SCENES_DIR) + "/occluder.json";
  ASSERT_EQ(run(scene + " --method hierarchical --eps 1e-3 --min-area 1e-4 --max-depth 6 " +
                "--quiet --report " + (dir_ / "report.json").string() + " --elements " +
                (dir_ / "elements.csv").string()),
            0)
      << read("err.txt");
  const nlohmann::json report = nlohmann::json::parse(read("report.json"));
  EXPECT_EQ(report.value("method", ""), "hierarchical");
  for (const char* key : {"nodes", "leaves", "depth", "links", "per_iteration", "elements"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  EXPECT_EQ(report.value("eps", 0.0), 1e-3);
  EXPECT_EQ(report.value("min_area", 0.0), 1e-4);
  EXPECT_EQ(report.value("max_depth", 0), 6);
  EXPECT_LE(report.value("depth", 99), 6);
  EXPECT_EQ(report.value("leaves", 0), report.value("elements", -1));
  const nlohmann::json& iterations = report["per_iteration"];
  ASSERT_TRUE(iterations.is_array());
  ASSERT_EQ(iterations.size(), report.value("iterations", size_t{0}));
  for (const char* key : {"links_added", "links", "leaves", "seconds"}) {
    EXPECT_TRUE(iterations[0].contains(key)) << key;
  }
  for (const char* phase : {"refine", "form_factors", "visibility", "gather", "push_pull"}) {
    EXPECT_TRUE(iterations[0]["seconds"].contains(phase)) << phase;
    EXPECT_TRUE(report["timings_s"].contains(phase)) << phase;
  }
  std::istringstream rows(read("elements.csv"));
  int lines = 0;
  for (std::string line; std::getline(rows, line);) ++lines;
  EXPECT_EQ(lines, report.value("leaves", 0) + 1);
}

TEST_F(HierarchicalCli, RefusesBadSettings) {
  const std::string scene = std::string(RADIOSITY_SCENES_DIR) + "/occluder.json";
  EXPECT_EQ(run(scene + " --method hierarchical --eps -1"), 2);
  EXPECT_NE(read("err.txt").find("--eps"), std::string::npos) << read("err.txt");
  EXPECT_EQ(run(scene + " --method hierarchical --max-depth 99"), 2);
  EXPECT_NE(read("err.txt").find("--max-depth"), std::string::npos) << read("err.txt");
  EXPECT_EQ(run(scene + " --links-of 3 --image " + (dir_ / "links.png").string()), 2);
  EXPECT_NE(read("err.txt").find("--links-of"), std::string::npos) << read("err.txt");
  EXPECT_FALSE(fs::exists(dir_ / "links.png"));
}

#if RADIOSITY_HAVE_IMAGES
// Thesis figure 3.10: one leaf's links drawn into the image change the pixels they cross.
TEST_F(HierarchicalCli, DrawsTheLinksOfOneLeaf) {
  const std::string scene = std::string(RADIOSITY_SCENES_DIR) + "/occluder.json";
  const std::string common =
      scene + " --method hierarchical --eps 1e-2 --width 64 --height 48 " + "--quiet --image ";
  ASSERT_EQ(run(common + (dir_ / "plain.exr").string()), 0) << read("err.txt");
  ASSERT_EQ(run(common + (dir_ / "links.exr").string() + " --links-of 0"), 0) << read("err.txt");
  ASSERT_EQ(run(common + (dir_ / "none.exr").string() + " --links-of 100000000"), 0);
  EXPECT_NE(read("err.txt").find("only"), std::string::npos) << read("err.txt");
  const auto pixels = [&](const char* name) {
    const auto in = OIIO::ImageInput::open((dir_ / name).string());
    EXPECT_TRUE(in) << name;
    std::vector<float> values(64 * 48 * 3);
    if (in) {
      EXPECT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, values.data())) << name;
    }
    return values;
  };
  const std::vector<float> plain = pixels("plain.exr");
  const std::vector<float> links = pixels("links.exr");
  int changed = 0;
  for (size_t i = 0; i < plain.size(); ++i) changed += plain[i] != links[i];
  EXPECT_GT(changed, 20) << "the links should cross many pixels";
  EXPECT_EQ(plain, pixels("none.exr"));
}
#endif

}  // namespace
}  // namespace radiosity
