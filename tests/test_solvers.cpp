// Tests of the CPU solvers: furnaces, agreement with the direct solve, reports and shadows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "lit_cube.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "solve/solver.h"
#include "util/input_error.h"

namespace radiosity {
namespace {

const Method kIterativeMethods[] = {Method::jacobi, Method::gauss_seidel, Method::progressive};
const Method kAllMethods[] = {Method::jacobi, Method::gauss_seidel, Method::progressive,
                              Method::direct};

Scene scene_file(const std::string& name) {
  return load_obj(std::string(RADIOSITY_SCENES_DIR) + "/" + name);
}

SolveSettings settings_for(Method method, double tolerance = 1e-7) {
  SolveSettings settings;
  settings.method = method;
  settings.backend = Backend::cpu;
  settings.tolerance = tolerance;
  return settings;
}

double total_power(const Mesh& mesh, const std::vector<glm::dvec3>& per_element) {
  double sum = 0.0;
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const glm::dvec3& x = per_element[i];
    sum += mesh.elements[i].area * (x.x + x.y + x.z);
  }
  return sum;
}

bool skips(const Solution& solution, const std::string& effect) {
  return std::any_of(solution.skipped.begin(), solution.skipped.end(),
                     [&](const SkippedEffect& s) { return s.effect == effect; });
}

// The element of `surface` whose centroid is nearest to `point`.
size_t element_nearest(const Mesh& mesh, int surface, const glm::dvec3& point) {
  size_t best = 0;
  double best_distance = INFINITY;
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const double d = glm::length(mesh.elements[i].centroid - point);
    if (mesh.elements[i].surface == surface && d < best_distance) {
      best = i;
      best_distance = d;
    }
  }
  return best;
}

// Every channel of every element within `relative` of the reference, measured against the
// larger of the element's own value and 1% of the scene's brightest (shadowed elements can be
// exactly black).
void expect_same_radiosity(const std::vector<glm::dvec3>& actual,
                           const std::vector<glm::dvec3>& reference, double relative,
                           const std::string& what) {
  ASSERT_EQ(actual.size(), reference.size()) << what;
  double brightest = 0.0;
  for (const glm::dvec3& b : reference) brightest = std::max({brightest, b.x, b.y, b.z});
  for (size_t i = 0; i < reference.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double scale = std::max(std::abs(reference[i][c]), 0.01 * brightest);
      ASSERT_NEAR(actual[i][c], reference[i][c], relative * scale)
          << what << ", element " << i << ", channel " << c;
    }
  }
}

TEST(SolverFurnace, UniformEmissionGivesEOverOneMinusRho) {
  // Six faces emitting E = 1 with rho = 0.5: B = E / (1 - rho) = 2 everywhere, since every
  // row of analytic factors in a closed convex room sums to 1.
  const Scene scene = scene_file("furnace-cube.obj");
  const Mesh mesh = build_mesh(scene, 0.25);
  for (const Method method : kAllMethods) {
    const Solution solution = solve(scene, mesh, settings_for(method));
    EXPECT_TRUE(solution.converged) << to_string(method);
    ASSERT_EQ(solution.radiosity.size(), mesh.elements.size());
    for (const glm::dvec3& b : solution.radiosity) {
      ASSERT_NEAR(b.x, 2.0, 1e-3) << to_string(method);
      ASSERT_NEAR(b.y, 2.0, 1e-3) << to_string(method);
      ASSERT_NEAR(b.z, 2.0, 1e-3) << to_string(method);
    }
  }
}

TEST(SolverFurnace, OneEmittingFaceConservesPower) {
  // A closed box with only its first face lit: all light stays in the room, and each bounce
  // keeps rho of it, so sum(A B) = sum(A E) / (1 - rho).
  struct Box {
    double depth;
    int receiver_samples;
    double tolerance;
  };
  // The discrete system conserves power only as far as the gathered factors are reciprocal
  // (column sums A_j as well as row sums 1). Receiver-centroid factors are not (columns of the
  // cube's 4 x 4 mesh were off by up to 4%, their defects cancelling on its symmetric mesh); the
  // near pairs' reciprocal quadrature (shared/pair_formfactor.h) leaves the direct solve
  // -1.5e-6 in the cube and, in a 1 x 1 x 1.7 box, +2.9e-4 with 1 receiver sample and +1.8e-5
  // with 4 x 4 (centroid factors: 1.1e-3 and 6e-5).
  for (const Box& box : {Box{1.0, 1, 1e-5}, Box{1.7, 1, 5e-4}, Box{1.7, 4, 1e-4}}) {
    const Scene furnace = scene_file("furnace-cube.obj");
    Scene scene;
    scene.polygons = furnace.polygons;
    for (Polygon& p : scene.polygons) {
      for (glm::dvec3& v : p.vertices) v.z *= box.depth;
    }
    scene.materials.push_back(Material{"wall", glm::dvec3(0.5), glm::dvec3(0.0)});
    scene.materials.push_back(Material{"lamp", glm::dvec3(0.5), glm::dvec3(1.0, 2.0, 3.0)});
    for (Polygon& p : scene.polygons) p.material = 0;
    scene.polygons[0].material = 1;
    const Mesh mesh = build_mesh(scene, 0.25);
    double emitted = 0.0;
    for (const Element& e : mesh.elements) {
      if (e.surface == 0) emitted += e.area * (1.0 + 2.0 + 3.0);
    }
    ASSERT_NEAR(emitted, 6.0 * box.depth, 1e-12);
    for (const Method method : kAllMethods) {
      SolveSettings settings = settings_for(method);
      settings.form_factor.receiver_samples = box.receiver_samples;
      const Solution solution = solve(scene, mesh, settings);
      EXPECT_TRUE(solution.converged) << to_string(method);
      const double expected = emitted / (1 - 0.5);
      EXPECT_NEAR(total_power(mesh, solution.radiosity), expected, box.tolerance * expected)
          << to_string(method) << " in a box of depth " << box.depth;
    }
  }
}

struct SmallScene {
  std::string file;
  double max_edge;
};

// Each method's answer against the direct dense solve of the same matrix.
TEST(SolverAgreement, IterativeMethodsMatchTheDirectSolve) {
  for (const SmallScene& small :
       {SmallScene{"thesis-box.obj", 0.2}, SmallScene{"occluder.obj", 0.5},
        SmallScene{"cornell-box.obj", 150.0}}) {
    const Scene scene = scene_file(small.file);
    const Mesh mesh = build_mesh(scene, small.max_edge);
    ASSERT_GE(mesh.elements.size(), 100u) << small.file;
    ASSERT_LE(mesh.elements.size(), 400u) << small.file;
    SolveSettings direct_settings = settings_for(Method::direct);
    direct_settings.visibility_rays = 16;
    const Solution direct = solve(scene, mesh, direct_settings);
    EXPECT_LT(direct.residual, 1e-12) << small.file;
    int jacobi_sweeps = 0, gauss_seidel_sweeps = 0;
    for (const Method method : kIterativeMethods) {
      SolveSettings settings = settings_for(method, 1e-9);
      settings.visibility_rays = 16;
      const Solution solution = solve(scene, mesh, settings);
      const std::string what = small.file + " " + to_string(method);
      EXPECT_TRUE(solution.converged) << what;
      EXPECT_LE(solution.residual, 1e-9) << what;
      expect_same_radiosity(solution.radiosity, direct.radiosity, 1e-5, what);
      if (method == Method::jacobi) jacobi_sweeps = solution.iterations;
      if (method == Method::gauss_seidel) gauss_seidel_sweeps = solution.iterations;
    }
    // Gauss-Seidel uses this sweep's values as soon as they exist. The occluder's light
    // reaches every receiver in one bounce, so both need the same two sweeps there.
    if (small.file == "occluder.obj") {
      EXPECT_LE(gauss_seidel_sweeps, jacobi_sweeps) << small.file;
    } else {
      EXPECT_LT(gauss_seidel_sweeps, jacobi_sweeps) << small.file;
    }
  }
}

TEST(SolverConvergence, BrightClosedRoomTakesFewSweepsUnderTheDefaultCap) {
  // Without the ambient step Jacobi took 917 sweeps at rho 0.99 (the default cap was 1,000) and
  // 9,000 or so at rho 0.999; the cap now grows with 1 / (1 - rho) for the progressive method
  // (whose shots at rho 0.999 would take this test a minute under the sanitizers).
  for (const double rho : {0.99, 0.999}) {
    const Scene scene = lit_cube(rho);
    const Mesh mesh = build_mesh(scene, 0.25);
    for (const Method method : kIterativeMethods) {
      if (method == Method::progressive && rho > 0.99) continue;
      SolveSettings settings = settings_for(method, 1e-4);
      const Solution solution = solve(scene, mesh, settings);
      const std::string what = std::to_string(rho) + " " + to_string(method);
      EXPECT_TRUE(solution.converged) << what;
      if (method != Method::progressive) {
        EXPECT_LE(solution.iterations, 20) << what;
      }
      const double expected = 3.0 / (1.0 - rho);
      EXPECT_NEAR(total_power(mesh, solution.radiosity), expected, 0.005 * expected) << what;
    }
  }
}

TEST(SolverConvergence, DefaultCapGrowsWithTheBrightestReflectance) {
  EXPECT_EQ(default_iteration_cap(1000, 0.8, 1e-4), 1000);
  // 2 ln(1e4) / 0.01 = 1842.07
  EXPECT_EQ(default_iteration_cap(1000, 0.99, 1e-4), 1843);
  EXPECT_EQ(default_iteration_cap(100, 0.999, 1e-4), 10000);
  EXPECT_EQ(default_iteration_cap(100, 1.0, 1e-4), 100 * kMaxDefaultCapFactor);
  EXPECT_EQ(default_iteration_cap(100, 0.0, 1e-4), 100);
  // A tolerance of 0 is never met: the cap still holds.
  EXPECT_LE(default_iteration_cap(100, 0.5, 0.0), 100 * kMaxDefaultCapFactor);
}

TEST(SolverReport, ConvergedRunsSayHowManyIterations) {
  const Scene scene = scene_file("thesis-box.obj");
  const Mesh mesh = build_mesh(scene, 0.25);
  for (const Method method : kAllMethods) {
    const Solution solution = solve(scene, mesh, settings_for(method, 1e-4));
    EXPECT_TRUE(solution.converged) << to_string(method);
    EXPECT_GT(solution.iterations, 0) << to_string(method);
    EXPECT_LE(solution.residual, 1e-4) << to_string(method);
    EXPECT_GT(solution.links, 0) << to_string(method);
  }
}

TEST(SolverReport, APerfectReflectorIsRefusedBeforeItIterates) {
  // A closed room of perfect reflectors with a light on: the power grows without bound, so
  // there is no solution to iterate towards (tests/test_hard_numerics.cpp has the rest).
  Scene scene = scene_file("furnace-cube.obj");
  scene.materials[0].reflectance = glm::dvec3(1.0);
  const Mesh mesh = build_mesh(scene, 0.5);
  for (const Method method : kIterativeMethods) {
    EXPECT_THROW(solve(scene, mesh, settings_for(method)), InputError) << to_string(method);
  }
}

TEST(SolverReport, ACappedSolveIsNotConverged) {
  const Scene scene = lit_cube(0.9);
  const Mesh mesh = build_mesh(scene, 0.5);
  for (const Method method : kIterativeMethods) {
    SolveSettings settings = settings_for(method);
    settings.max_iterations = 2;
    const Solution solution = solve(scene, mesh, settings);
    EXPECT_FALSE(solution.converged) << to_string(method);
    EXPECT_EQ(solution.iterations, 2) << to_string(method);
    EXPECT_GT(solution.residual, settings.tolerance) << to_string(method);
    EXPECT_NE(solution.not_converged_reason.find("reached the cap"), std::string::npos)
        << solution.not_converged_reason;
  }
}

TEST(SolverVisibility, TheOccluderCastsAShadow) {
  const Scene scene = scene_file("occluder.obj");
  constexpr int kFloor = 0;
  const Mesh mesh = build_mesh(scene, 0.5);
  const size_t under = element_nearest(mesh, kFloor, {0, 0, 0});
  const size_t far_out = element_nearest(mesh, kFloor, {2.75, 0, 2.75});
  SolveSettings settings = settings_for(Method::jacobi);
  settings.visibility_rays = 16;
  const Solution shadowed = solve(scene, mesh, settings);
  EXPECT_FALSE(skips(shadowed, "visibility"));
  EXPECT_LT(shadowed.radiosity[under].x, shadowed.radiosity[far_out].x);
  // The element is in the umbra (every segment from it to the light crosses the occluder), and
  // nothing else lights it: the occluder faces up, away from the floor.
  EXPECT_EQ(shadowed.radiosity[under].x, 0.0);

  settings.visibility_rays = 0;
  const Solution unoccluded = solve(scene, mesh, settings);
  EXPECT_TRUE(skips(unoccluded, "visibility"));
  // Without the occluder, straight under the light is brighter than far out.
  EXPECT_GT(unoccluded.radiosity[under].x, unoccluded.radiosity[far_out].x);
  // Far out nothing is in the way: the same but for the ambient steps (whose scale sums over
  // the whole scene), which shrink to rounding as the solve converges.
  EXPECT_NEAR(unoccluded.radiosity[far_out].x, shadowed.radiosity[far_out].x,
              1e-8 * shadowed.radiosity[far_out].x);
}

TEST(SolverVisibility, SkippedInAConvexRoom) {
  const Scene scene = scene_file("furnace-cube.obj");
  const Mesh mesh = build_mesh(scene, 0.5);
  SolveSettings settings = settings_for(Method::jacobi);
  settings.visibility_rays = 16;
  EXPECT_TRUE(skips(solve(scene, mesh, settings), "visibility"));
}

TEST(SolverDeterminism, RunsRepeatBitForBit) {
  const Scene scene = scene_file("occluder.obj");
  const Mesh mesh = build_mesh(scene, 0.5);
  for (const Method method : kAllMethods) {
    SolveSettings settings = settings_for(method, 1e-6);
    settings.visibility_rays = 16;
    const Solution first = solve(scene, mesh, settings);
    const Solution second = solve(scene, mesh, settings);
    settings.threads = 1;
    const Solution one_thread = solve(scene, mesh, settings);
    ASSERT_EQ(first.radiosity.size(), second.radiosity.size());
    EXPECT_EQ(first.iterations, second.iterations) << to_string(method);
    for (size_t i = 0; i < first.radiosity.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(first.radiosity[i][c], second.radiosity[i][c])
            << to_string(method) << ", element " << i;
        ASSERT_EQ(first.radiosity[i][c], one_thread.radiosity[i][c])
            << to_string(method) << " on one thread, element " << i;
      }
    }
  }
}

}  // namespace
}  // namespace radiosity
