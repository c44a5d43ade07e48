// The resident solve of live mode on both backends: a change of E or rho re-iterates the kept
// hierarchy and links, and the solution scales as the linear system says.
#include <gtest/gtest.h>

#include <functional>
#include <glm/common.hpp>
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
SolveSettings coarse_settings(Backend backend = Backend::cpu) {
  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.backend = backend;
  settings.hierarchical.eps = 1e-3;
  settings.threads = 2;
  return settings;
}

ClRuntime* runtime_for(Backend backend) {
  return backend == Backend::opencl ? &test_support::shared_runtime() : nullptr;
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

// Each behaviour on both backends: the CPU keeps its hierarchy in host memory, OpenCL in the
// device's buffers.
class ResidentSolveOn : public ::testing::TestWithParam<Backend> {
 protected:
  SolveSettings settings() const { return coarse_settings(GetParam()); }
  ClRuntime* runtime() const { return runtime_for(GetParam()); }

  // The solve of `resident` after the light of `scene` is set to `factor` times its emission.
  static HierarchicalResult relit(ResidentSolve& resident, const Scene& scene, double factor,
                                  const std::function<void(long long, double)>& progress = {}) {
    const size_t light = material_named(scene, "light");
    Material changed = scene.materials[light];
    changed.emission *= factor;
    resident.set_material(light, changed);
    return resident.solve(progress);
  }
};

TEST_P(ResidentSolveOn, FirstSolveIsTheOrdinarySolve) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, settings(), runtime());
  const HierarchicalResult live = resident.solve(nullptr);
  const HierarchicalResult ordinary = solve_hierarchical(scene, settings(), runtime());
  ASSERT_EQ(live.solution.radiosity.size(), ordinary.solution.radiosity.size());
  EXPECT_EQ(live.solution.radiosity, ordinary.solution.radiosity);
  EXPECT_EQ(live.solution.iterations, ordinary.solution.iterations);
  EXPECT_EQ(live.solution.links, ordinary.solution.links);
}

// The oracle's thresholds are fractions of the radiated power: twice the light asks for the
// links the first light did, but for those within the convergence tolerance of a threshold
// (the B they were decided on was settled only to it), and B doubles.
TEST_P(ResidentSolveOn, TwiceTheLightGivesTwiceThePowerOnTheKeptLinks) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, settings(), runtime());
  const HierarchicalResult before = resident.solve(nullptr);
  long long progress_calls = 0;
  const HierarchicalResult after = relit(
      resident, scene, 2.0, [&](long long iteration, double) { progress_calls = iteration; });
  EXPECT_TRUE(after.solution.converged);
  EXPECT_EQ(progress_calls, after.solution.iterations);
  EXPECT_EQ(after.leaves.elements.size(), before.leaves.elements.size());
  EXPECT_GE(after.solution.links, before.solution.links);
  EXPECT_LE(after.solution.links, before.solution.links + before.solution.links / 1000);
  EXPECT_EQ(after.stats.initial_links, before.stats.initial_links);
  EXPECT_EQ(after.solution.timings_s.count("initial_linking"), 0u);
  EXPECT_NEAR(radiated_power(after) / radiated_power(before), 2.0, 2.0 * kPowerTolerance);
  for (size_t i = 0; i < after.solution.radiosity.size(); ++i) {
    const glm::dvec3 expected = 2.0 * before.solution.radiosity[i];
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(after.solution.radiosity[i][c], expected[c], 0.01 * expected[c] + 1e-6)
          << "leaf " << i << " channel " << c;
    }
  }
}

TEST_P(ResidentSolveOn, LightsOffGiveZeroAndOnAgainTheFirstSolution) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, settings(), runtime());
  const HierarchicalResult first = resident.solve(nullptr);
  const HierarchicalResult dark = relit(resident, scene, 0.0);
  EXPECT_TRUE(dark.solution.converged);
  EXPECT_EQ(dark.leaves.elements.size(), first.leaves.elements.size());
  for (const glm::dvec3& b : dark.solution.radiosity) ASSERT_EQ(b, glm::dvec3(0.0));
  const HierarchicalResult again = relit(resident, scene, 1.0);
  EXPECT_TRUE(again.solution.converged);
  EXPECT_NEAR(radiated_power(again) / radiated_power(first), 1.0, kPowerTolerance);
}

TEST_P(ResidentSolveOn, DarkerWallsReflectLess) {
  const Scene scene = cornell_box();
  ResidentSolve resident(scene, settings(), runtime());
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

INSTANTIATE_TEST_SUITE_P(Backends, ResidentSolveOn,
                         ::testing::Values(Backend::cpu, Backend::opencl),
                         [](const ::testing::TestParamInfo<Backend>& info) {
                           return std::string(to_string(info.param));
                         });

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

// The device's re-solve against the CPU's double reference, after a change that moves the light
// (darker walls, a coloured light) and so refines where the new B asks: the same leaves, each B
// within float rounding and the convergence tolerance of the CPU's, and both near a new solve of
// the changed scene.
TEST(ResidentSolve, DeviceResolveMatchesTheCpuAfterAChange) {
  const Scene scene = cornell_box();
  ResidentSolve cpu(scene, coarse_settings(Backend::cpu), nullptr);
  ResidentSolve device(scene, coarse_settings(Backend::opencl), runtime_for(Backend::opencl));
  cpu.solve(nullptr);
  device.solve(nullptr);
  Scene changed = scene;
  const size_t white = material_named(scene, "white");
  const size_t light = material_named(scene, "light");
  changed.materials[white].reflectance *= 0.6;
  changed.materials[light].emission *= glm::dvec3(1.0, 0.5, 0.25);
  for (size_t m : {white, light}) {
    cpu.set_material(m, changed.materials[m]);
    device.set_material(m, changed.materials[m]);
  }
  const HierarchicalResult on_cpu = cpu.solve(nullptr);
  const HierarchicalResult on_device = device.solve(nullptr);
  ASSERT_TRUE(on_device.solution.converged);
  ASSERT_EQ(on_device.leaves.elements.size(), on_cpu.leaves.elements.size());
  EXPECT_EQ(on_device.solution.links, on_cpu.solution.links);
  double difference = 0.0, total = 0.0;
  for (size_t i = 0; i < on_cpu.solution.radiosity.size(); ++i) {
    const double area = on_cpu.leaves.elements[i].area;
    difference += area * channel_sum(glm::abs(on_device.solution.radiosity[i] -
                                              on_cpu.solution.radiosity[i]));
    total += area * channel_sum(on_cpu.solution.radiosity[i]);
  }
  EXPECT_LT(difference / total, 2e-3);
  const HierarchicalResult fresh = solve_hierarchical(changed, coarse_settings(Backend::cpu));
  EXPECT_NEAR(radiated_power(on_device) / radiated_power(fresh), 1.0, 5e-3);
}

TEST(ResidentSolve, ServesTheHierarchicalMethodOnly) {
  SolveSettings settings = coarse_settings();
  settings.method = Method::jacobi;
  EXPECT_THROW(ResidentSolve(cornell_box(), settings, nullptr), InputError);
}

}  // namespace
}  // namespace radiosity
