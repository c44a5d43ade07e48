// The effects a scene does not call for: each skip reported, and the skipping solve equal to the
// one that computes everything (SolveSettings::skip_unneeded_effects off).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "lit_cube.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "solve/solver.h"

namespace radiosity {
namespace {

Scene scene_file(const std::string& name) {
  return load_obj(std::string(RADIOSITY_SCENES_DIR) + "/" + name);
}

bool skips(const Solution& solution, const std::string& effect) {
  return std::any_of(solution.skipped.begin(), solution.skipped.end(),
                     [&](const SkippedEffect& s) { return s.effect == effect; });
}

SolveSettings settings_for(Method method, bool skip) {
  SolveSettings settings;
  settings.method = method;
  settings.tolerance = 1e-7;
  settings.visibility_rays = 16;
  settings.skip_unneeded_effects = skip;
  return settings;
}

// The same B to rounding: a skip that left out something that mattered differs far more.
void expect_same_radiosity(const std::vector<glm::dvec3>& skipping,
                           const std::vector<glm::dvec3>& full) {
  ASSERT_EQ(skipping.size(), full.size());
  double largest = 0.0;
  for (const glm::dvec3& b : full) largest = std::max({largest, b.x, b.y, b.z});
  for (size_t i = 0; i < full.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(skipping[i][c], full[i][c], 1e-12 * largest)
          << "element " << i << " channel " << c;
    }
  }
}

struct SkipCase {
  const char* scene;
  double max_edge;
  Method method;
  const char* effect;  // reported by the skipping solve only
};

void PrintTo(const SkipCase& c, std::ostream* os) {
  *os << c.scene << ", " << to_string(c.method) << ", " << c.effect;
}

class UniformSkip : public ::testing::TestWithParam<SkipCase> {};

TEST_P(UniformSkip, GivesTheFullSolveAndSaysSo) {
  const SkipCase& c = GetParam();
  const Scene scene = scene_file(c.scene);
  const Mesh mesh = build_mesh(scene, c.max_edge);
  const Solution skipping = solve(scene, mesh, settings_for(c.method, true));
  const Solution full = solve(scene, mesh, settings_for(c.method, false));
  EXPECT_TRUE(skips(skipping, c.effect));
  EXPECT_TRUE(full.skipped.empty());
  ASSERT_TRUE(skipping.converged);
  ASSERT_TRUE(full.converged);
  EXPECT_EQ(skipping.iterations, full.iterations);
  expect_same_radiosity(skipping.radiosity, full.radiosity);
}

// The occluder's shadow and the Cornell box's blocks: pairs whose shaft is empty get V = 1,
// the rest still see their occluders (the umbra stays black). The emitters of the occluder
// scene and of the facing plates reflect nothing, so their rows are left out. The occluder
// scene and the bright cube are grey: shooting carries one channel for three.
INSTANTIATE_TEST_SUITE_P(
    Scenes, UniformSkip,
    ::testing::Values(SkipCase{"occluder.obj", 0.5, Method::jacobi, "pair visibility"},
                      SkipCase{"occluder.obj", 0.5, Method::progressive, "pair visibility"},
                      SkipCase{"cornell-box.obj", 120.0, Method::jacobi, "pair visibility"},
                      SkipCase{"occluder.obj", 0.5, Method::gauss_seidel, "black receivers"},
                      SkipCase{"occluder.obj", 0.5, Method::direct, "black receivers"},
                      SkipCase{"occluder.obj", 0.5, Method::progressive, "black receivers"},
                      SkipCase{"facing-plates.obj", 0.25, Method::jacobi, "black receivers"},
                      SkipCase{"furnace-cube.obj", 0.5, Method::jacobi, "visibility"},
                      SkipCase{"occluder.obj", 0.5, Method::progressive, "colour"},
                      SkipCase{"bright-cube.obj", 0.5, Method::progressive, "colour"}),
    [](const ::testing::TestParamInfo<SkipCase>& info) {
      std::string name = std::string(info.param.scene) + "_" + to_string(info.param.method) + "_" +
                         info.param.effect;
      for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return name;
    });

TEST(UniformSkip, NoBlackReceiversWhereEveryElementReflects) {
  const Scene scene = scene_file("furnace-cube.obj");
  const Solution solution =
      solve(scene, build_mesh(scene, 0.5), settings_for(Method::jacobi, true));
  EXPECT_FALSE(skips(solution, "black receivers"));
}

TEST(UniformSkip, EveryChannelWhereSomeColourIsNotGrey) {
  const Scene scene = scene_file("cornell-box.obj");
  const Solution solution =
      solve(scene, build_mesh(scene, 120.0), settings_for(Method::progressive, true));
  EXPECT_FALSE(skips(solution, "colour"));
}

TEST(UniformSkip, NoPairVisibilityWhereEveryRayIsTraced) {
  const Scene scene = scene_file("occluder.obj");
  SolveSettings settings = settings_for(Method::jacobi, true);
  settings.visibility_rays = 0;
  const Solution solution = solve(scene, build_mesh(scene, 0.5), settings);
  EXPECT_FALSE(skips(solution, "pair visibility"));
}

TEST(InterreflectionSkip, GivesTheFullSolve) {
  Scene scene = lit_cube(0.5);
  for (Material& m : scene.materials) m.reflectance = glm::dvec3(0.0);
  const Mesh mesh = build_mesh(scene, 0.5);
  for (const Method method : {Method::jacobi, Method::progressive}) {
    const Solution skipping = solve(scene, mesh, settings_for(method, true));
    const Solution full = solve(scene, mesh, settings_for(method, false));
    EXPECT_TRUE(skips(skipping, "interreflection"));
    EXPECT_FALSE(skips(full, "interreflection"));
    expect_same_radiosity(skipping.radiosity, full.radiosity);
  }
}

SolveSettings hierarchical_settings(bool skip) {
  SolveSettings settings = settings_for(Method::hierarchical, skip);
  settings.tolerance = 1e-6;
  settings.hierarchical.eps = 1e-3;
  return settings;
}

// The CPU's links whose nodes have nothing between them take V = 1 without rays: the same
// hierarchy (its refinement reads V) and the same B as tracing every ray.
TEST(HierarchicalSkip, UnoccludedLinksGiveTheFullSolve) {
  const Scene scene = scene_file("occluder.obj");
  const HierarchicalResult skipping = solve_hierarchical(scene, hierarchical_settings(true));
  const HierarchicalResult full = solve_hierarchical(scene, hierarchical_settings(false));
  EXPECT_TRUE(skips(skipping.solution, "pair visibility"));
  EXPECT_TRUE(full.solution.skipped.empty());
  EXPECT_EQ(skipping.solution.links, full.solution.links);
  ASSERT_EQ(skipping.leaves.elements.size(), full.leaves.elements.size());
  for (size_t i = 0; i < full.leaves.elements.size(); ++i) {
    ASSERT_EQ(skipping.leaves.elements[i].centroid, full.leaves.elements[i].centroid) << i;
  }
  expect_same_radiosity(skipping.solution.radiosity, full.solution.radiosity);
}

}  // namespace
}  // namespace radiosity
