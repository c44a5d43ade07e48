// The hard closed scenes of bench/hard_cases.py, solved by every method that applies on both
// backends: a box whose surfaces (both sides of what stands in it too) all have one reflectance
// rho reflects all light until it is absorbed, so sum(A B) = sum(A E) / (1 - rho) exactly.
// Each case: its exact total, the tolerance it is held to, no NaN or Inf, and (where both
// backends solve it) the device within float rounding of the CPU.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "opencl_test_support.h"
#include "scene/scene.h"
#include "solve/solver.h"

namespace radiosity {
namespace {

using namespace test_support;
using Quad = std::vector<glm::dvec3>;

// The corners ordered counter-clockwise about `normal`.
Quad facing(Quad corners, glm::dvec3 normal) {
  const glm::dvec3 n = glm::cross(corners[1] - corners[0], corners[2] - corners[0]);
  if (glm::dot(n, normal) < 0.0) std::reverse(corners.begin(), corners.end());
  return corners;
}

struct HardScene {
  Scene scene;
  double exact = 0.0;  // sum(A B) per channel

  void add(const Quad& corners, glm::dvec3 normal, bool emits) {
    Polygon p;
    p.vertices = facing(corners, normal);
    p.material = emits ? 1 : 0;
    scene.polygons.push_back(p);
    if (emits) {
      exact += glm::length(glm::cross(corners[1] - corners[0], corners[3] - corners[0]));
    }
  }
  // A plate: the same corners facing both ways.
  void add_two_sided(const Quad& corners, glm::dvec3 normal, bool emits) {
    add(corners, normal, emits);
    add(corners, -normal, emits);
  }
};

// [0, lx] x [0, ly] x [0, lz] facing inwards, the face named `lit` emitting 1, rho everywhere.
HardScene box(double lx, double ly, double lz, double rho, const std::string& lit) {
  HardScene s;
  s.scene.materials = {Material{"wall", glm::dvec3(rho), glm::dvec3(0.0)},
                       Material{"lamp", glm::dvec3(rho), glm::dvec3(1.0)}};
  const auto face = [&](const char* name, Quad q, glm::dvec3 n) { s.add(q, n, lit == name); };
  face("floor", {{0, 0, 0}, {lx, 0, 0}, {lx, 0, lz}, {0, 0, lz}}, {0, 1, 0});
  face("ceiling", {{0, ly, 0}, {lx, ly, 0}, {lx, ly, lz}, {0, ly, lz}}, {0, -1, 0});
  face("back", {{0, 0, 0}, {lx, 0, 0}, {lx, ly, 0}, {0, ly, 0}}, {0, 0, 1});
  face("front", {{0, 0, lz}, {lx, 0, lz}, {lx, ly, lz}, {0, ly, lz}}, {0, 0, -1});
  face("left", {{0, 0, 0}, {0, ly, 0}, {0, ly, lz}, {0, 0, lz}}, {1, 0, 0});
  face("right", {{lx, 0, 0}, {lx, ly, 0}, {lx, ly, lz}, {lx, 0, lz}}, {-1, 0, 0});
  return s;
}

Quad horizontal_square(double y, double low, double high) {
  return {{low, y, low}, {high, y, low}, {high, y, high}, {low, y, high}};
}

HardScene scene_named(const std::string& name) {
  HardScene s = name == "slab"       ? box(1, 0.2, 3, 0.95, "floor")
                : name == "corridor" ? box(1000, 1, 1, 0.8, "left")
                                     : box(1, 1, 1, 0.8, name == "two_sided_lamp" ? "" : "floor");
  if (name == "two_sided_lamp") s.add_two_sided(horizontal_square(0.5, 0.4, 0.6), {0, 1, 0}, true);
  if (name == "shelf") s.add_two_sided(horizontal_square(0.5, 0.25, 0.75), {0, 1, 0}, false);
  if (name == "fin") {
    s.add_two_sided({{0.5, 0, 0.25}, {0.5, 0, 0.75}, {0.5, 0.5, 0.75}, {0.5, 0.5, 0.25}},
                    {1, 0, 0}, false);
  }
  if (name == "plate_1e-6_above_floor") {
    s.add_two_sided(horizontal_square(1e-6, 0.25, 0.75), {0, 1, 0}, false);
  }
  const double rho = s.scene.materials[0].reflectance.x;
  s.exact /= 1.0 - rho;
  return s;
}

struct HardCase {
  const char* scene;
  Method method;
  double tolerance;  // of sum(A B), relative
};

std::string case_name(const ::testing::TestParamInfo<HardCase>& info) {
  std::string name = std::string(info.param.scene) + "_" + to_string(info.param.method);
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

struct Solved {
  std::vector<glm::dvec3> radiosity;
  std::vector<double> areas;
  bool converged = false;
};

Solved solve_case(const HardScene& s, Method method, Backend backend) {
  SolveSettings settings;
  settings.method = method;
  settings.backend = backend;
  ClRuntime* runtime = backend == Backend::opencl ? &shared_runtime() : nullptr;
  Solved out;
  if (method == Method::hierarchical) {
    const HierarchicalResult r = solve_hierarchical(s.scene, settings, runtime);
    out.radiosity = r.solution.radiosity;
    for (const Element& e : r.leaves.elements) out.areas.push_back(e.area);
    out.converged = r.solution.converged;
  } else {
    const Mesh mesh = build_mesh(s.scene, default_max_edge(s.scene));
    const Solution r = solve(s.scene, mesh, settings, runtime);
    out.radiosity = r.radiosity;
    for (const Element& e : mesh.elements) out.areas.push_back(e.area);
    out.converged = r.converged;
  }
  return out;
}

// sum(A B) per channel, after checking every value is finite and not negative.
glm::dvec3 checked_power(const Solved& solved) {
  glm::dvec3 power(0.0);
  for (size_t i = 0; i < solved.radiosity.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_TRUE(std::isfinite(solved.radiosity[i][c]) && solved.radiosity[i][c] >= 0.0)
          << "element " << i << " channel " << c << ": " << solved.radiosity[i][c];
    }
    power += solved.areas[i] * solved.radiosity[i];
  }
  return power;
}

class HardCases : public OpenClTest, public ::testing::WithParamInterface<HardCase> {};

TEST_P(HardCases, ConserveTheClosedScenesPower) {
  const HardCase& c = GetParam();
  const HardScene s = scene_named(c.scene);
  const Solved cpu = solve_case(s, c.method, Backend::cpu);
  ASSERT_TRUE(cpu.converged);
  const glm::dvec3 cpu_power = checked_power(cpu);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(cpu_power[k], s.exact, c.tolerance * s.exact) << "cpu";
  if (c.method == Method::gauss_seidel || c.method == Method::direct) return;  // CPU methods
  const Solved device = solve_case(s, c.method, Backend::opencl);
  ASSERT_TRUE(device.converged);
  const glm::dvec3 device_power = checked_power(device);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(device_power[k], s.exact, c.tolerance * s.exact) << "opencl";
    EXPECT_NEAR(device_power[k], cpu_power[k], 5e-3 * cpu_power[k]) << "opencl against cpu";
  }
}

// Measured (bench/hard_cases.py, both backends): every case here within 1%. The full matrix in
// the 1000:1 corridor is -0.09% (before each pair's form factors came from one quadrature over
// its smaller element: -28%, the wall elements beside the lit cap receiving, at their centres,
// 63% of what it sends); the hierarchy's slab room -0.16% (+2.7% while a leaf's inherited links
// could not be scaled below half), its shelf, fin and plate -0.52%, -0.22% and +0.38% on the CPU
// (-1.16%, -0.75% and +0.85% while a link from the emitting floor split only its receiver,
// -2.3% and -2.1% for the shelf and fin while fully occluded links stayed coarse).
INSTANTIATE_TEST_SUITE_P(
    Scenes, HardCases,
    ::testing::Values(HardCase{"two_sided_lamp", Method::jacobi, 0.01},
                      HardCase{"shelf", Method::jacobi, 0.01},
                      HardCase{"shelf", Method::gauss_seidel, 0.01},
                      HardCase{"fin", Method::jacobi, 0.01},
                      HardCase{"plate_1e-6_above_floor", Method::jacobi, 0.01},
                      HardCase{"plate_1e-6_above_floor", Method::gauss_seidel, 0.01},
                      HardCase{"slab", Method::jacobi, 0.01},
                      HardCase{"corridor", Method::jacobi, 0.01},
                      HardCase{"corridor", Method::gauss_seidel, 0.01},
                      HardCase{"corridor", Method::progressive, 0.01},
                      HardCase{"corridor", Method::direct, 0.01},
                      HardCase{"corridor", Method::hierarchical, 0.01},
                      HardCase{"two_sided_lamp", Method::hierarchical, 0.01},
                      HardCase{"plate_1e-6_above_floor", Method::hierarchical, 0.01},
                      HardCase{"slab", Method::hierarchical, 0.01},
                      HardCase{"fin", Method::hierarchical, 0.01},
                      HardCase{"shelf", Method::hierarchical, 0.01}),
    case_name);

// The same input gives the same bits: a hard case solved twice on each backend.
class HardCaseReruns : public OpenClTest {};

TEST_F(HardCaseReruns, GiveTheSameBits) {
  const HardScene s = scene_named("shelf");
  for (Backend backend : {Backend::cpu, Backend::opencl}) {
    const Solved first = solve_case(s, Method::jacobi, backend);
    const Solved second = solve_case(s, Method::jacobi, backend);
    ASSERT_EQ(first.radiosity.size(), second.radiosity.size());
    for (size_t i = 0; i < first.radiosity.size(); ++i) {
      ASSERT_EQ(first.radiosity[i], second.radiosity[i]) << to_string(backend) << " element " << i;
    }
  }
}

}  // namespace
}  // namespace radiosity
