// The resident solve of live mode: a change of E or rho re-iterates the kept hierarchy, and the
// solution scales as the linear system says.
#include <gtest/gtest.h>

#include <string>

#include "opencl_test_support.h"
#include "scene/scene_file.h"
#include "solve/resident_solve.h"
#include "solve/solver.h"
#include "util/input_error.h"
#include "util/numbers.h"

namespace radiosity {
namespace {

// A coarse hierarchy, so that each solve takes a fraction of a second.
SolveSettings coarse_settings() {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.hierarchical.eps = 1e-3;
  settings.threads = 2;
  return settings;
}

Scene cornell_box() {
  return load_scene(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.json").scene;
}

size_t material_named(const Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    if (scene.materials[i].name == name) return i;
  }
  ADD_FAILURE() << "no material " << name;
  return 0;
}

double radiated_power(const HierarchicalResult& result) {
  double power = 0.0;
  for (size_t i = 0; i < result.leaves.elements.size(); ++i) {
    power += result.leaves.elements[i].area * channel_sum(result.solution.radiosity[i]);
  }
  return power;
}

// The relative error that a solve converged to the tolerance leaves in the radiated power.
constexpr double kPowerTolerance = 1e-3;

TEST(ResidentSolve, FirstSolveIsTheOrdinarySolve) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, coarse_settings(), nullptr);
  const HierarchicalResult live = resident.solve(nullptr);
  const HierarchicalResult ordinary = solve_hierarchical(scene, coarse_settings());
  ASSERT_EQ(live.solution.radiosity.size(), ordinary.solution.radiosity.size());
  EXPECT_EQ(live.solution.radiosity, ordinary.solution.radiosity);
  EXPECT_EQ(live.solution.iterations, ordinary.solution.iterations);
}

TEST(ResidentSolve, TwiceTheLightGivesTwiceThePowerOnTheSameLinks) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, coarse_settings(), nullptr);
  const HierarchicalResult before = resident.solve(nullptr);
  const size_t light = material_named(scene, "light");
  Material brighter = scene.materials[light];
  brighter.emission *= 2.0;
  resident.set_material(light, brighter);
  long long progress_calls = 0;
  const HierarchicalResult after =
      resident.solve([&](long long iteration, double) { progress_calls = iteration; });
  EXPECT_TRUE(after.solution.converged);
  EXPECT_EQ(progress_calls, after.solution.iterations);
  EXPECT_EQ(after.leaves.elements.size(), before.leaves.elements.size());
  EXPECT_NEAR(radiated_power(after) / radiated_power(before), 2.0, 2.0 * kPowerTolerance);
}

TEST(ResidentSolve, LightsOffGiveZeroAndOnAgainTheFirstSolution) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, coarse_settings(), nullptr);
  const double first = radiated_power(resident.solve(nullptr));
  const size_t light = material_named(scene, "light");
  Material off = scene.materials[light];
  off.emission = glm::dvec3(0.0);
  resident.set_material(light, off);
  const HierarchicalResult dark = resident.solve(nullptr);
  EXPECT_TRUE(dark.solution.converged);
  for (const glm::dvec3& b : dark.solution.radiosity) ASSERT_EQ(b, glm::dvec3(0.0));
  resident.set_material(light, scene.materials[light]);
  EXPECT_NEAR(radiated_power(resident.solve(nullptr)) / first, 1.0, kPowerTolerance);
}

TEST(ResidentSolve, DarkerWallsReflectLess) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, coarse_settings(), nullptr);
  const double first = radiated_power(resident.solve(nullptr));
  const size_t white = material_named(scene, "white");
  Material darker = scene.materials[white];
  darker.reflectance *= 0.5;
  resident.set_material(white, darker);
  const HierarchicalResult after = resident.solve(nullptr);
  EXPECT_TRUE(after.solution.converged);
  EXPECT_LT(radiated_power(after), 0.9 * first);
  EXPECT_EQ(resident.scene().materials[white].reflectance, darker.reflectance);
}

TEST(ResidentSolve, RefusesMaterialsOutOfRangeAndKeepsTheOldOne) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, coarse_settings(), nullptr);
  const size_t white = material_named(scene, "white");
  Material bad = scene.materials[white];
  bad.reflectance = glm::dvec3(1.5, 0.5, 0.5);
  EXPECT_THROW(resident.set_material(white, bad), InputError);
  bad.reflectance = scene.materials[white].reflectance;
  bad.emission = glm::dvec3(-1.0, 0.0, 0.0);
  EXPECT_THROW(resident.set_material(white, bad), InputError);
  EXPECT_THROW(resident.set_material(scene.materials.size(), scene.materials[white]), InputError);
  EXPECT_EQ(resident.scene().materials[white].reflectance, scene.materials[white].reflectance);
}

// On the device every solve is new, on the runtime kept: the oracle's thresholds are fractions
// of the radiated power, so twice the light makes the same leaves and twice the power; dark, the
// page keeps its mesh.
TEST(ResidentSolve, OpenClSolvesAgainOnTheKeptRuntime) {
  const Scene scene = cornell_box();
  SolveSettings settings = coarse_settings();
  settings.backend = Backend::opencl;
  ResidentSolve resident(scene, settings, &test_support::shared_runtime());
  const HierarchicalResult before = resident.solve(nullptr);
  const size_t light = material_named(scene, "light");
  Material changed = scene.materials[light];
  changed.emission *= 2.0;
  resident.set_material(light, changed);
  const HierarchicalResult brighter = resident.solve(nullptr);
  EXPECT_EQ(brighter.leaves.elements.size(), before.leaves.elements.size());
  EXPECT_NEAR(radiated_power(brighter) / radiated_power(before), 2.0, 2.0 * kPowerTolerance);
  changed.emission = glm::dvec3(0.0);
  resident.set_material(light, changed);
  const HierarchicalResult dark = resident.solve(nullptr);
  EXPECT_EQ(dark.leaves.elements.size(), before.leaves.elements.size());
  EXPECT_EQ(radiated_power(dark), 0.0);
}

TEST(ResidentSolve, ServesTheHierarchicalMethodOnly) {
  SolveSettings settings = coarse_settings();
  settings.method = Method::jacobi;
  EXPECT_THROW(ResidentSolve(cornell_box(), settings, nullptr), InputError);
}

}  // namespace
}  // namespace radiosity
