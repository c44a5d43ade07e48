// Tests of the clusters above the root polygons: the far-field form factor against the members'
// exact sum, the tree, and clustered hierarchical solves against closed forms and against the
// solve that links every pair of roots.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "lit_cube.h"
#include "mesh/cluster_tree.h"
#include "mesh/hierarchy.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "shared/cluster_formfactor.h"
#include "shared/formfactor.h"
#include "solve/cpu/hierarchical.h"
#include "solve/cpu/link_evaluator.h"
#include "solve/resident_solve.h"
#include "solve/scene_form_factors.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "solve/solver.h"
#include "util/numbers.h"
#include "visibility/bvh.h"

namespace radiosity {
namespace {

// Every quad of `scene` cut into k x k quads and each of those into two triangles; the other
// polygons as they are.
Scene in_small_triangles(const Scene& scene, int k) {
  Scene out = scene;
  out.polygons.clear();
  for (const Polygon& p : scene.polygons) {
    const std::vector<glm::dvec3>& v = p.vertices;
    if (v.size() != 4) {
      out.polygons.push_back(p);
      continue;
    }
    const auto at = [&](double s, double t) {
      return v[0] * ((1 - s) * (1 - t)) + v[1] * (s * (1 - t)) + v[2] * (s * t) +
             v[3] * ((1 - s) * t);
    };
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        const double s0 = double(i) / k, s1 = double(i + 1) / k;
        const double t0 = double(j) / k, t1 = double(j + 1) / k;
        out.polygons.push_back({{at(s0, t0), at(s1, t0), at(s1, t1)}, p.material, p.source_line});
        out.polygons.push_back({{at(s0, t0), at(s1, t1), at(s0, t1)}, p.material, p.source_line});
      }
    }
  }
  return out;
}

Scene scene_file(const std::string& name) {
  return load_obj(std::string(RADIOSITY_SCENES_DIR) + "/" + name);
}

SolveSettings clustered_settings(Clustering clustering, double eps) {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.hierarchical.clustering = clustering;
  settings.hierarchical.eps = eps;
  settings.tolerance = 1e-5;
  return settings;
}

// A cluster of `count` small triangles about `centre`, their normals drawn within `spread`
// radians of +z (pi: any direction), as a hierarchy of roots.
Scene triangle_cloud(int count, glm::dvec3 centre, double spread, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Scene scene;
  scene.materials.push_back(Material{"grey", glm::dvec3(0.5), glm::dvec3(0.0)});
  for (int i = 0; i < count; ++i) {
    const double cos_theta = 1.0 - unit(random) * (1.0 - std::cos(spread));
    const double phi = 2.0 * kPi * unit(random);
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const glm::dvec3 n(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta);
    const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(helper, n)) * 0.02;
    const glm::dvec3 w = glm::cross(n, u);
    const glm::dvec3 c =
        centre + 0.3 * glm::dvec3(unit(random) - 0.5, unit(random) - 0.5, unit(random) - 0.5);
    scene.polygons.push_back({{c - u - w, c + u - w, c + w}, 0, 0});
  }
  return scene;
}

double exact_projected_area(const Hierarchy& h, glm::dvec3 w) {
  double sum = 0.0;
  for (int r = 0; r < h.root_count; ++r) sum += h.area[r] * std::max(0.0, glm::dot(h.normal[r], w));
  return sum;
}

std::vector<int> all_roots(const Hierarchy& h) {
  std::vector<int> roots(h.root_count);
  for (int r = 0; r < h.root_count; ++r) roots[r] = r;
  return roots;
}

std::vector<glm::dvec3> directions(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<glm::dvec3> out;
  for (int i = 0; i < count; ++i) {
    out.push_back(glm::normalize(glm::dvec3(normal(random), normal(random), normal(random))));
  }
  return out;
}

TEST(ClusterFormFactor, ProjectedAreaIsExactWhereTheNormalConeDecides) {
  // Normals within 0.2 rad of +z: from directions more than 0.2 rad above the horizon every
  // member faces w (P = N . w), from more than 0.2 rad below none does (P = 0).
  const Hierarchy h(triangle_cloud(200, glm::dvec3(0.0), 0.2, 7));
  const ClusterShape shape = cluster_shape(h, all_roots(h).data(), h.root_count);
  int decided = 0;
  for (const glm::dvec3& w : directions(400, 11)) {
    if (std::abs(w.z) < std::sin(0.2) + 1e-9) continue;
    ++decided;
    const double exact = exact_projected_area(h, w);
    EXPECT_NEAR(cl_projected_area(&shape, w), exact, 1e-12 * shape.area) << w.x << " " << w.z;
    if (w.z < 0.0) {
      EXPECT_EQ(cl_projected_area(&shape, w), 0.0);
    }
  }
  EXPECT_GT(decided, 300);
}

TEST(ClusterFormFactor, ProjectedAreaOfAnyNormalsIsWithinAFewPercentOfTheArea) {
  // The harmonics up to order 2 miss the clamped cosine's higher bands: at most 0.0625 of a
  // single normal's area (at its normal and opposite it). A cluster of many orientations does
  // better; it stays within the bounds either way.
  for (double spread : {0.6, 1.2, 2.0, kPi}) {
    const Hierarchy h(triangle_cloud(300, glm::dvec3(0.0), spread, 3));
    const ClusterShape shape = cluster_shape(h, all_roots(h).data(), h.root_count);
    double worst = 0.0;
    for (const glm::dvec3& w : directions(500, 5)) {
      const double p = cl_projected_area(&shape, w);
      const double exact = exact_projected_area(h, w);
      worst = std::max(worst, std::abs(p - exact) / shape.area);
      EXPECT_GE(p, std::max(0.0, glm::dot(shape.area_vector, w)) - 1e-12 * shape.area);
      EXPECT_LE(p, shape.area * (1.0 + 1e-12));
    }
    std::printf("normals within %.2f rad: worst |P - exact| = %.4f of the area\n", spread, worst);
    EXPECT_LT(worst, 0.0625) << spread;
  }
}

TEST(ClusterFormFactor, FarClusterMatchesTheSumOfItsMembersAnalyticFormFactors) {
  // A receiver point at CL_LINK_SEPARATION cluster radii and beyond, in directions all round.
  const Hierarchy h(triangle_cloud(150, glm::dvec3(0.0), 1.0, 9));
  const ClusterShape shape = cluster_shape(h, all_roots(h).data(), h.root_count);
  double worst = 0.0;
  for (double distance : {CL_LINK_SEPARATION, CL_SCENE_SEPARATION, 8.0 * CL_SCENE_SEPARATION}) {
    for (const glm::dvec3& w : directions(200, 13)) {
      const glm::dvec3 x = shape.centroid + w * (distance * shape.radius * 1.001);
      const glm::dvec3 n = -w;  // facing the cluster
      double exact = 0.0;
      for (int r = 0; r < h.root_count; ++r) {
        exact += ff_polygon(x, n, h.corners[r].data(), h.corner_count[r], h.normal[r]);
      }
      const double approx = cl_point_to_cluster(x, n, &shape);
      // Relative to what all of the cluster would give facing the point.
      const double scale = shape.area / (kPi * glm::dot(x - shape.centroid, x - shape.centroid));
      worst = std::max(worst, std::abs(approx - exact) / scale);
    }
    std::printf("at %.0f cluster radii: worst |F - exact| = %.4f of A / (pi d^2)\n", distance,
                worst);
  }
  EXPECT_LT(worst, 0.06);
}

TEST(ClusterFormFactor, ClusterToClusterGivesEachMemberItsShareOfTheExactFormFactor) {
  // Two clouds of 150 small triangles, normals within 0.3 rad of facing each other: the receiver
  // at the origin, the sender beyond 4 receiver radii (CL_SCENE_SEPARATION, as link_pair asks),
  // straight above and 40 degrees aside. Each receiving member takes n . G.
  for (double distance : {1.5, 3.0}) {
    for (double aside : {0.0, 0.7}) {
      const glm::dvec3 centre(distance * std::sin(aside), 0.0, distance * std::cos(aside));
      Scene scene = triangle_cloud(150, glm::dvec3(0.0), 0.3, 21);
      for (Polygon p : triangle_cloud(150, centre, 0.3, 22).polygons) {
        std::reverse(p.vertices.begin(), p.vertices.end());  // facing -z
        scene.polygons.push_back(p);
      }
      const Hierarchy h(scene);
      const std::vector<int> roots = all_roots(h);
      const ClusterShape receiver = cluster_shape(h, roots.data(), 150);
      const ClusterShape sender = cluster_shape(h, roots.data() + 150, 150);
      ASSERT_TRUE(cl_far(sender.centroid, sender.radius, &receiver, CL_SCENE_SEPARATION));
      const glm::dvec3 g = cl_cluster_to_cluster(&receiver, &sender);
      double exact_sum = 0.0, approx_sum = 0.0, area = 0.0, worst = 0.0;
      std::vector<double> exact(150);
      for (int i = 0; i < 150; ++i) {
        for (int j = 150; j < 300; ++j) {
          exact[i] += ff_polygon(h.centroid[i], h.normal[i], h.corners[j].data(), h.corner_count[j],
                                 h.normal[j]);
        }
        exact_sum += h.area[i] * exact[i];
        approx_sum += h.area[i] * glm::dot(h.normal[i], g);
        area += h.area[i];
      }
      for (int i = 0; i < 150; ++i) {
        worst = std::max(worst, std::abs(glm::dot(h.normal[i], g) - exact[i]) * area / exact_sum);
      }
      std::printf(
          "sender at %.1f, %.0f degrees aside: sum %+.2f%%, worst member %.1f%% of the "
          "mean F\n",
          distance, aside * 180.0 / kPi, 100.0 * (approx_sum / exact_sum - 1.0), 100.0 * worst);
      // The sum to a fraction of a percent; each member as the receiver's extent lets it: the
      // members nearest the sender take more than the mean, those farthest less.
      EXPECT_NEAR(approx_sum, exact_sum, 0.005 * exact_sum);
      EXPECT_LT(worst, distance < 2.0 ? 0.5 : 0.25);
    }
  }
}

TEST(ClusterTree, HoldsEveryRootOnceAndAddsUpItsChildren) {
  const Hierarchy h(in_small_triangles(scene_file("cornell-box.obj"), 3));
  const ClusterTree tree(h);
  std::vector<int> seen(h.root_count, 0);
  for (int root : tree.members) ++seen[root];
  for (int r = 0; r < h.root_count; ++r) ASSERT_EQ(seen[r], 1) << r;
  EXPECT_EQ(tree.member_count[0], h.root_count);
  for (size_t i = 0; i < tree.size(); ++i) {
    const int c = static_cast<int>(i);
    const ClusterShape& shape = tree.shape[c];
    if (tree.is_leaf(c)) {
      EXPECT_LE(tree.member_count[c], kClusterLeafRoots);
      continue;
    }
    const int a = tree.first_child(c), b = tree.second_child[c];
    EXPECT_EQ(tree.first_member[a], tree.first_member[c]);
    EXPECT_EQ(tree.first_member[b], tree.first_member[a] + tree.member_count[a]);
    EXPECT_EQ(tree.member_count[a] + tree.member_count[b], tree.member_count[c]);
    EXPECT_NEAR(tree.shape[a].area + tree.shape[b].area, shape.area, 1e-12 * shape.area);
    for (int k = 0; k < CL_HARMONICS; ++k) {
      EXPECT_NEAR(tree.shape[a].harmonics[k] + tree.shape[b].harmonics[k], shape.harmonics[k],
                  1e-12 * shape.area);
    }
  }
  // Every corner of a cluster's roots lies within its radius of its centroid.
  for (size_t i = 0; i < tree.size(); ++i) {
    const int c = static_cast<int>(i);
    for (int k = 0; k < tree.member_count[c]; ++k) {
      const int root = tree.members[tree.first_member[c] + k];
      for (int j = 0; j < h.corner_count[root]; ++j) {
        EXPECT_LE(glm::length(h.corners[root][j] - tree.shape[c].centroid),
                  tree.shape[c].radius * (1.0 + 1e-12));
      }
    }
  }
}

TEST(ClusterTree, SceneFormFactorThroughTheClustersMatchesTheSumOverEveryRoot) {
  // Each root's scene form factor, the clusters far from it counted whole (cl_point_to_cluster),
  // against the analytic F to every root one by one (in the closed cube 1 at every centroid), at
  // every root or every k-th. The bounds are about twice what CL_SCENE_SEPARATION gives: at 3
  // radii instead of 4 the errors grow 2 to 4 times (and a clustered solve runs 8-10% faster).
  struct Case {
    const char* name;
    Scene scene;
    int every;
    double mean_bound, worst_bound;
  };
  const Case cases[] = {
      {"furnace cube, 1,728 triangles", in_small_triangles(scene_file("furnace-cube.obj"), 12), 1,
       1.2e-4, 6e-4},
      {"Cornell box, 1,152 triangles", in_small_triangles(scene_file("cornell-box.obj"), 6), 1,
       1.6e-4, 8e-4},
      {"office, 19,692 triangles", scene_file("office.obj"), 97, 8e-4, 4.5e-3},
  };
  for (const Case& c : cases) {
    Hierarchy h(c.scene);
    const ClusterTree tree(h);
    set_scene_form_factors(h, 0, 1, 2, &tree);
    double error_sum = 0.0, worst = 0.0;
    int count = 0;
    for (int r = 0; r < h.root_count; r += c.every) {
      double exact = 0.0;
      for (int s = 0; s < h.root_count; ++s) {
        exact += ff_element_to_element(h.corners[r].data(), h.corner_count[r], h.normal[r],
                                       h.centroid[r], h.corners[s].data(), h.corner_count[s],
                                       h.normal[s], h.centroid[s], h.area[s], FF_KIND_ANALYTIC, 1);
      }
      const double error = std::abs(h.scene_form_factor[r] - exact);
      error_sum += error;
      worst = std::max(worst, error);
      ++count;
    }
    std::printf("%s: scene F through clusters off by %.2e on the mean, %.2e at worst (%d roots)\n",
                c.name, error_sum / count, worst, count);
    EXPECT_LT(error_sum / count, c.mean_bound) << c.name;
    EXPECT_LT(worst, c.worst_bound) << c.name;
  }
}

TEST(ClusterTree, SixPointsKeepTheClustersCovariance) {
  // A 2 x 1 rectangle: the points lie at its edge midpoints (sqrt(3) times the half-axes of a
  // uniform side L, L / sqrt(12)), and F from above matches the exact polygon's to 1.5% at 1.8
  // radii and 0.1% at 3.6.
  Scene scene;
  scene.materials.push_back(Material{"grey", glm::dvec3(0.5), glm::dvec3(0.0)});
  scene.polygons.push_back({{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}, 0, 0});
  const Hierarchy h(scene);
  const int root = 0;
  const ClusterShape shape = cluster_shape(h, &root, 1);
  std::vector<double> half_axes;
  for (const glm::dvec3& s : shape.spread) half_axes.push_back(glm::length(s));
  std::sort(half_axes.begin(), half_axes.end());
  EXPECT_NEAR(half_axes[0], 0.0, 1e-12);
  EXPECT_NEAR(half_axes[1], 0.5, 1e-12);
  EXPECT_NEAR(half_axes[2], 1.0, 1e-12);
  for (const auto& [height, tolerance] : {std::pair{2.0, 0.015}, std::pair{4.0, 0.001}}) {
    const glm::dvec3 x(1.0, 0.5, height), n(0.0, 0.0, -1.0);
    const double exact = ff_polygon(x, n, h.corners[0].data(), 4, h.normal[0]);
    EXPECT_NEAR(cl_point_to_cluster(x, n, &shape), exact, tolerance * exact) << height;
  }
}

TEST(ClusteredHierarchy, FurnaceOfSmallTrianglesKeepsEOverOneMinusRho) {
  // The closed cube in 6 x 2 x 12^2 = 1,728 triangles, each emitting E = 1 with rho = 0.5:
  // B = 2 everywhere.
  const Scene scene = in_small_triangles(scene_file("furnace-cube.obj"), 12);
  const HierarchicalResult hr =
      solve_hierarchical(scene, clustered_settings(Clustering::automatic, 1e-4));
  ASSERT_TRUE(hr.solution.converged);
  EXPECT_GT(hr.stats.clusters, 0);
  EXPECT_GT(hr.stats.cluster_links, 0);
  double power = 0.0, area = 0.0, worst = 0.0;
  for (size_t i = 0; i < hr.leaves.elements.size(); ++i) {
    const double a = hr.leaves.elements[i].area;
    power += a * hr.solution.radiosity[i].x;
    area += a;
    worst = std::max(worst, std::abs(hr.solution.radiosity[i].x - 2.0));
  }
  std::printf("clustered furnace: mean B %.6f, worst |B - 2| %.2e, %lld clusters, %lld links\n",
              power / area, worst, hr.stats.clusters, hr.stats.cluster_links);
  EXPECT_NEAR(power / area, 2.0, 2.0 * 2e-3);
  EXPECT_LT(worst, 2.0 * 1e-2);
}

TEST(ClusteredHierarchy, OneLitFaceConservesPower) {
  // sum A B = sum A E / (1 - rho) in the closed cube, in small triangles.
  const Scene scene = in_small_triangles(lit_cube(0.8, glm::dvec3(1.0, 2.0, 3.0)), 12);
  const HierarchicalResult hr = solve_hierarchical(scene, clustered_settings(Clustering::on, 1e-4));
  ASSERT_TRUE(hr.solution.converged);
  glm::dvec3 power(0.0);
  for (size_t i = 0; i < hr.leaves.elements.size(); ++i) {
    power += hr.leaves.elements[i].area * hr.solution.radiosity[i];
  }
  for (int c = 0; c < 3; ++c) {
    const double expected = (c + 1.0) / (1.0 - 0.8);
    EXPECT_NEAR(power[c], expected, 5e-3 * expected) << "channel " << c;
  }
  std::printf("lit cube in triangles, rho 0.8: power %+.3f%%\n", 100.0 * (power.x * 0.2 - 1.0));
}

// Per input polygon, sum A B over its leaves (channels summed).
std::map<int, double> surface_power(const HierarchicalResult& hr) {
  std::map<int, double> power;
  for (size_t i = 0; i < hr.leaves.elements.size(); ++i) {
    power[hr.leaves.elements[i].surface] +=
        hr.leaves.elements[i].area * channel_sum(hr.solution.radiosity[i]);
  }
  return power;
}

// The relative L1 distance of two solutions' powers per input polygon.
double surface_power_error(const HierarchicalResult& hr, const HierarchicalResult& reference) {
  const std::map<int, double> a = surface_power(reference), b = surface_power(hr);
  double difference = 0.0, total = 0.0;
  for (const auto& [surface, power] : a) {
    difference += std::abs(b.at(surface) - power);
    total += power;
  }
  return difference / total;
}

double total_power(const HierarchicalResult& hr) {
  double total = 0.0;
  for (const auto& [surface, power] : surface_power(hr)) total += power;
  return total;
}

TEST(ClusteredHierarchy, ApproachesTheSolveThatLinksEveryPairOfRootsAsEpsShrinks) {
  // The Cornell box (blocks and shadows) in 16 x 2 x 4^2 = 512 triangles. A cluster link sees
  // its cluster's B and V as uniform over it, so where the part of a cluster that is hidden is
  // also the part in shadow, a coarse link gives too little light (at eps 1e-3 about -0.45%
  // here); the oracle splits such links as eps shrinks.
  const Scene scene = in_small_triangles(scene_file("cornell-box.obj"), 4);
  const HierarchicalResult coarse =
      solve_hierarchical(scene, clustered_settings(Clustering::on, 1e-3));
  const HierarchicalResult fine =
      solve_hierarchical(scene, clustered_settings(Clustering::on, 1e-4));
  const HierarchicalResult coarse_pairs =
      solve_hierarchical(scene, clustered_settings(Clustering::off, 1e-3));
  const HierarchicalResult fine_pairs =
      solve_hierarchical(scene, clustered_settings(Clustering::off, 1e-4));
  for (const HierarchicalResult* hr : {&coarse, &fine, &coarse_pairs, &fine_pairs}) {
    ASSERT_TRUE(hr->solution.converged);
  }
  const double coarse_error = surface_power_error(coarse, fine_pairs);
  const double fine_error = surface_power_error(fine, fine_pairs);
  const double pairs_error = surface_power_error(coarse_pairs, fine_pairs);
  std::printf(
      "against every pair at eps 1e-4, L1 of the triangles' power: clustered %.3f%% at "
      "1e-3 (%lld initial links), %.3f%% at 1e-4; pairs %.3f%% at 1e-3 (%lld); total "
      "%+.3f%%, %+.3f%%, %+.3f%%\n",
      100.0 * coarse_error, coarse.stats.initial_links, 100.0 * fine_error, 100.0 * pairs_error,
      coarse_pairs.stats.initial_links,
      100.0 * (total_power(coarse) / total_power(fine_pairs) - 1.0),
      100.0 * (total_power(fine) / total_power(fine_pairs) - 1.0),
      100.0 * (total_power(coarse_pairs) / total_power(fine_pairs) - 1.0));
  EXPECT_LT(coarse_error, 2.0 * pairs_error);
  EXPECT_NEAR(total_power(coarse), total_power(fine_pairs), 0.006 * total_power(fine_pairs));
  EXPECT_LT(fine_error, 0.005);
  EXPECT_NEAR(total_power(fine), total_power(fine_pairs), 0.001 * total_power(fine_pairs));
  EXPECT_LT(coarse.stats.initial_links, coarse_pairs.stats.initial_links / 2);
}

TEST(ClusteredHierarchy, FaintLinksTakeFewerRaysAndKeepTheSolution) {
  // The Cornell box in 512 triangles at eps 1e-4: about one link in seven ends faint. Their V
  // from 4 rays instead of 16 (cast again with 16 once a link brightens) keeps the solution as
  // near to every pair's as all 16 rays do; the default rays of a faint link are fewer.
  const Scene scene = in_small_triangles(scene_file("cornell-box.obj"), 4);
  SolveSettings settings = clustered_settings(Clustering::on, 1e-4);
  ASSERT_LT(settings.hierarchical.faint_rays, settings.visibility_rays);
  const HierarchicalResult faint = solve_hierarchical(scene, settings);
  settings.hierarchical.faint_rays = settings.visibility_rays;
  const HierarchicalResult all_rays = solve_hierarchical(scene, settings);
  const HierarchicalResult pairs =
      solve_hierarchical(scene, clustered_settings(Clustering::off, 1e-4));
  for (const HierarchicalResult* hr : {&faint, &all_rays, &pairs}) {
    ASSERT_TRUE(hr->solution.converged);
  }
  const double faint_error = surface_power_error(faint, pairs);
  const double all_rays_error = surface_power_error(all_rays, pairs);
  std::printf(
      "faint links (%lld of %lld) with 4 rays: L1 of the triangles' power against every "
      "pair %.3f%% (all 16 rays: %.3f%%), between the two %.3f%%; total %+.3f%% (%+.3f%%)\n",
      faint.stats.faint_links, faint.solution.links, 100.0 * faint_error, 100.0 * all_rays_error,
      100.0 * surface_power_error(faint, all_rays),
      100.0 * (total_power(faint) / total_power(pairs) - 1.0),
      100.0 * (total_power(all_rays) / total_power(pairs) - 1.0));
  EXPECT_GT(faint.stats.faint_links, faint.solution.links / 10);
  EXPECT_EQ(all_rays.stats.faint_links, 0);
  EXPECT_LT(faint_error, all_rays_error + 0.001);
  EXPECT_LT(surface_power_error(faint, all_rays), 0.001);
  EXPECT_NEAR(total_power(faint), total_power(all_rays), 0.001 * total_power(all_rays));
}

// The Cornell box in 512 triangles with its red wall as material `red` emitting `emission`.
Scene with_red_wall_emitting(const Scene& scene, size_t red, double emission) {
  Scene out = scene;
  out.materials[red].emission = glm::dvec3(emission);
  return out;
}

size_t material_named(const Scene& scene, const std::string& name) {
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    if (scene.materials[m].name == name) return m;
  }
  ADD_FAILURE() << "no material " << name;
  return 0;
}

TEST(ClusteredHierarchy, ARelightThatBrightensASurfaceCastsItsFaintLinksAgain) {
  // The Cornell box in 512 triangles, its red wall glowing faintly (E = 0.01), solved; then the
  // wall made to emit more than the lamp does (E = 8): its links that were faint carry most of
  // the light now, and are cast again with all 16 rays before the oracle decides by them. So
  // the relit solve with faint rays stays as near to the one where every link takes 16 as the
  // first solves are; a relit solve that kept the old 4 rays would not.
  const Scene box = in_small_triangles(scene_file("cornell-box.obj"), 4);
  const size_t red = material_named(box, "red");
  const Scene scene = with_red_wall_emitting(box, red, 0.01);
  Material emitting = scene.materials[red];
  emitting.emission = glm::dvec3(8.0);
  SolveSettings settings = clustered_settings(Clustering::on, 1e-4);
  ASSERT_LT(settings.hierarchical.faint_rays, settings.visibility_rays);
  const auto first_and_relit = [&](const SolveSettings& s) {
    ResidentSolve resident(scene, s, nullptr);
    std::pair<HierarchicalResult, HierarchicalResult> out;
    out.first = resident.solve({});
    resident.set_material(red, emitting);
    out.second = resident.solve({});
    EXPECT_EQ(resident.leaves_version(), out.second.stats.nodes == out.first.stats.nodes ? 1 : 2);
    return out;
  };
  const auto [faint, faint_relit] = first_and_relit(settings);
  settings.hierarchical.faint_rays = settings.visibility_rays;
  const auto [all_rays, all_rays_relit] = first_and_relit(settings);
  ASSERT_TRUE(faint_relit.solution.converged);
  ASSERT_TRUE(all_rays_relit.solution.converged);
  EXPECT_EQ(faint_relit.solution.timings_s.count("initial_linking"), 0u) << "the same hierarchy";
  EXPECT_GT(faint_relit.stats.faint_links, 0);
  EXPECT_LT(faint_relit.stats.faint_links, faint.stats.faint_links) << "links the wall brightened";
  EXPECT_GT(total_power(faint_relit), 2.0 * total_power(faint)) << "the wall outshines the lamp";
  const double first_error = surface_power_error(faint, all_rays);
  const double relit_error = surface_power_error(faint_relit, all_rays_relit);
  std::printf("faint rays against all 16, L1 of the triangles' power: first %.4f%%, relit %.4f%%\n",
              100.0 * first_error, 100.0 * relit_error);
  // Without the recast after the relight: 0.030% against the first solves' 0.017%, and the
  // faint links grow in number (11,919 from 11,063).
  EXPECT_LT(relit_error, 1.5 * first_error);
  EXPECT_NEAR(total_power(faint_relit), total_power(all_rays_relit),
              0.001 * total_power(all_rays_relit));
}

TEST(ClusteredHierarchy, ARelightThatChangesWhichSurfacesEmitBuildsTheClustersAgain) {
  // The tree keeps the roots that emit apart from those beside them, so a relight that makes
  // the dark red wall emit starts the hierarchy again from the new lights: the same bits as a
  // solver made for them. Relights of the lamp's strength, and of the wall off and on again
  // (roots that emitted when the tree was built), keep the hierarchy.
  const Scene box = in_small_triangles(scene_file("cornell-box.obj"), 4);
  const size_t red = material_named(box, "red");
  const Scene lit = with_red_wall_emitting(box, red, 2.0);
  const SolveSettings settings = clustered_settings(Clustering::on, 1e-3);
  const PolygonBvh bvh(box.polygons);
  HierarchicalCpuSolver relit(box, &bvh, settings);
  const HierarchicalResult first = relit.solve(LeafMesh::when_grown);
  relit.set_materials(lit);
  const HierarchicalResult second = relit.solve(LeafMesh::when_grown);
  const HierarchicalResult fresh =
      HierarchicalCpuSolver(lit, &bvh, settings).solve(LeafMesh::when_grown);
  ASSERT_TRUE(second.solution.converged);
  EXPECT_EQ(second.solution.timings_s.count("initial_linking"), 1u) << "linked again";
  EXPECT_FALSE(second.leaves.elements.empty()) << "a new tree's leaves";
  ASSERT_EQ(second.solution.radiosity.size(), fresh.solution.radiosity.size());
  EXPECT_EQ(second.solution.links, fresh.solution.links);
  for (size_t i = 0; i < fresh.solution.radiosity.size(); ++i) {
    ASSERT_EQ(second.solution.radiosity[i], fresh.solution.radiosity[i]) << "leaf " << i;
  }
  EXPECT_GT(total_power(second), 1.5 * total_power(first));

  // The lamp twice as bright, then the wall dark again and then glowing again: the same tree.
  Scene brighter = lit;
  brighter.materials[material_named(lit, "light")].emission *= 2.0;
  Scene wall_off = brighter;
  wall_off.materials[red].emission = glm::dvec3(0.0);
  long long nodes = second.stats.nodes;
  for (const Scene* relight : {&brighter, &wall_off, &brighter}) {
    relit.set_materials(*relight);
    const HierarchicalResult again = relit.solve(LeafMesh::when_grown);
    ASSERT_TRUE(again.solution.converged);
    EXPECT_EQ(again.solution.timings_s.count("initial_linking"), 0u) << "the same hierarchy";
    EXPECT_GE(again.stats.nodes, nodes);
    nodes = again.stats.nodes;
  }
}

TEST(ClusteredHierarchy, APairsVisibilityIsTheSameBothWays) {
  // What lets the roots' first links share one cast per pair: V(a, b) = V(b, a), bit for bit,
  // with the faint link's rays and with all of them.
  const Scene scene = in_small_triangles(scene_file("cornell-box.obj"), 2);
  const Hierarchy h(scene);
  const PolygonBvh bvh(scene.polygons);
  const LinkEvaluator evaluator(scene, h, &bvh, clustered_settings(Clustering::on, 1e-3));
  ASSERT_TRUE(evaluator.fewer_faint_rays());
  int partial = 0;
  for (int a = 0; a < h.root_count; a += 3) {
    for (int b = 1; b < h.root_count; b += 7) {
      if (a == b) continue;
      for (bool faint : {false, true}) {
        const float forward = evaluator.visibility(a, b, faint);
        ASSERT_EQ(forward, evaluator.visibility(b, a, faint)) << a << " " << b << " " << faint;
        partial += forward > 0.0f && forward < 1.0f;
      }
    }
  }
  EXPECT_GT(partial, 10);  // pairs behind the blocks, not only open or closed ones
}

TEST(ClusteredHierarchy, FaintRaysLeaveTheSolveWithoutClustersAsItIs) {
  // Without clusters every link takes all the rays, as on the device.
  const Scene scene = scene_file("cornell-box.obj");
  SolveSettings settings = clustered_settings(Clustering::off, 1e-3);
  const HierarchicalResult fewer = solve_hierarchical(scene, settings);
  settings.hierarchical.faint_rays = settings.visibility_rays;
  const HierarchicalResult all_rays = solve_hierarchical(scene, settings);
  EXPECT_EQ(fewer.stats.faint_links, 0);
  ASSERT_EQ(fewer.solution.radiosity.size(), all_rays.solution.radiosity.size());
  for (size_t i = 0; i < fewer.solution.radiosity.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(fewer.solution.radiosity[i][c], all_rays.solution.radiosity[i][c]) << i;
    }
  }
}

TEST(ClusteredHierarchy, EmittersAndTheSurfacesBesideThemShareNoCluster) {
  // The empty Cornell box in 5 x 2 x 6^2 + 2 x 36 = 432 triangles: nothing but the lamp, just
  // below the ceiling, hides anything, and it hides the ceiling, not itself. Clusters that mixed
  // lamp and ceiling came out 1.7% too dark at eps 1e-3.
  const Scene scene = in_small_triangles(scene_file("cornell-box-empty.obj"), 6);
  const HierarchicalResult clustered =
      solve_hierarchical(scene, clustered_settings(Clustering::on, 1e-3));
  const HierarchicalResult pairs =
      solve_hierarchical(scene, clustered_settings(Clustering::off, 1e-4));
  ASSERT_TRUE(clustered.solution.converged);
  ASSERT_TRUE(pairs.solution.converged);
  std::printf("empty box in triangles: clustered at eps 1e-3 %+.3f%% of every pair at 1e-4\n",
              100.0 * (total_power(clustered) / total_power(pairs) - 1.0));
  EXPECT_NEAR(total_power(clustered), total_power(pairs), 0.002 * total_power(pairs));
}

TEST(ClusteredHierarchy, InitialLinksGrowFarSlowerThanThePairs) {
  // Four times the triangles: the pairs grow 16 times, the clustered links about 4 log 4.
  SolveSettings settings = clustered_settings(Clustering::on, 1e-2);
  settings.max_iterations = 1;
  std::vector<long long> links;
  std::vector<int> roots;
  for (int k : {8, 16}) {
    const Scene scene = in_small_triangles(scene_file("furnace-cube.obj"), k);
    links.push_back(solve_hierarchical(scene, settings).stats.initial_links);
    roots.push_back(static_cast<int>(scene.polygons.size()));
  }
  const double growth = double(links[1]) / double(links[0]);
  std::printf("%d -> %d triangles: initial links %lld -> %lld (x%.2f)\n", roots[0], roots[1],
              links[0], links[1], growth);
  EXPECT_LT(growth, 7.0);
  EXPECT_LT(double(links[1]), 0.1 * double(roots[1]) * double(roots[1]));
}

TEST(ClusteredHierarchy, ClustersFarFromEachOtherShareTheirLinks) {
  // The closed cube with one face lit, in 6 x 2 x 16^2 = 3,072 triangles: groups of triangles
  // on opposite and adjacent faces see each other through one link between their clusters, not
  // one per root (76 links to clusters per root without them, 42 with them), and the cube keeps
  // sum A E / (1 - rho).
  const Scene scene = in_small_triangles(lit_cube(0.8, glm::dvec3(1.0, 2.0, 3.0)), 16);
  const HierarchicalResult hr = solve_hierarchical(scene, clustered_settings(Clustering::on, 1e-3));
  ASSERT_TRUE(hr.solution.converged);
  const double roots = static_cast<double>(scene.polygons.size());
  std::printf("%lld links between clusters of %lld links to clusters, %.1f per root\n",
              hr.stats.cluster_pair_links, hr.stats.cluster_links,
              double(hr.stats.cluster_links) / roots);
  EXPECT_GT(hr.stats.cluster_pair_links, 0);
  EXPECT_LT(double(hr.stats.cluster_links), 55.0 * roots);
  glm::dvec3 power(0.0);
  for (size_t i = 0; i < hr.leaves.elements.size(); ++i) {
    power += hr.leaves.elements[i].area * hr.solution.radiosity[i];
  }
  for (int c = 0; c < 3; ++c) {
    const double expected = (c + 1.0) / (1.0 - 0.8);
    EXPECT_NEAR(power[c], expected, 5e-3 * expected) << "channel " << c;
  }
}

TEST(ClusteredHierarchy, RunsRepeatBitForBitOnAnyThreads) {
  const Scene scene = in_small_triangles(scene_file("cornell-box.obj"), 3);
  SolveSettings settings = clustered_settings(Clustering::on, 1e-3);
  const HierarchicalResult first = solve_hierarchical(scene, settings);
  settings.threads = 1;
  const HierarchicalResult one_thread = solve_hierarchical(scene, settings);
  ASSERT_EQ(first.leaves.elements.size(), one_thread.leaves.elements.size());
  EXPECT_EQ(first.solution.links, one_thread.solution.links);
  EXPECT_EQ(first.stats.cluster_links, one_thread.stats.cluster_links);
  for (size_t i = 0; i < first.leaves.elements.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(first.solution.radiosity[i][c], one_thread.solution.radiosity[i][c]) << i;
    }
  }
}

TEST(ClusteredHierarchy, FewRootsAreNotClusteredAndTheReportSaysSo) {
  const HierarchicalResult hr = solve_hierarchical(scene_file("cornell-box.obj"),
                                                   clustered_settings(Clustering::automatic, 1e-3));
  EXPECT_EQ(hr.stats.clusters, 0);
  const auto said = std::find_if(hr.solution.skipped.begin(), hr.solution.skipped.end(),
                                 [](const SkippedEffect& s) { return s.effect == "clustering"; });
  ASSERT_NE(said, hr.solution.skipped.end());
  EXPECT_NE(said->reason.find("fewer than 512"), std::string::npos) << said->reason;
}

}  // namespace
}  // namespace radiosity
