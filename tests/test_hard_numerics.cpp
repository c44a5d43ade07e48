// Numerics that must hold whatever the scene's placement and units: a scene far from the origin
// or with extreme emission gives the same B, a system without a finite solution is refused, and
// no NaN, Inf or negative B is ever reported as converged; coplanar overlapping polygons warn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "lit_cube.h"
#include "mesh/mesh.h"
#include "opencl_test_support.h"
#include "radiosity_run.h"
#include "scene/scene.h"
#include "scene/scene_file.h"
#include "solve/coplanar_overlap.h"
#include "solve/cpu/methods.h"
#include "solve/solution_check.h"
#include "solve/solver.h"
#include "util/input_error.h"

namespace radiosity {
namespace {

using test_support::OpenClTest;
using test_support::shared_runtime;
using test_support::TemporaryDirectory;

// Coarse, so that each solve takes a fraction of a second on two cores.
constexpr double kMaxEdge = 100.0;  // of the Cornell box's 556
constexpr int kRays = 4;
// The agreement the issue asks for: 0.1%, per element where bright (or 1e-3 of the brightest).
constexpr double kAgreement = 1e-3;

const Method kCpuMethods[] = {Method::jacobi, Method::gauss_seidel, Method::progressive,
                              Method::direct, Method::hierarchical};
const Method kOpenClMethods[] = {Method::jacobi, Method::progressive, Method::hierarchical};

Scene cornell_box() { return load_obj(std::string(RADIOSITY_SCENES_DIR) + "/cornell-box.obj"); }

// The scene's positions times `scale`, then moved by `offset` on every axis.
Scene transformed(Scene scene, double scale, double offset) {
  for (Polygon& p : scene.polygons) {
    for (glm::dvec3& v : p.vertices) v = v * scale + glm::dvec3(offset);
  }
  return scene;
}

Scene with_emission_times(Scene scene, double factor) {
  for (Material& m : scene.materials) m.emission *= factor;
  return scene;
}

SolveSettings settings_for(Method method, Backend backend) {
  SolveSettings settings;
  settings.method = method;
  settings.backend = backend;
  settings.visibility_rays = kRays;
  settings.tolerance = 1e-6;
  // Not 1e-3: there one of this Cornell box's links carries a power within rounding of the
  // threshold, and the solves in other units refine it differently (4,560 and 4,554 links).
  settings.hierarchical.eps = 1.1e-3;
  settings.hierarchical.min_area = 1e-3;
  settings.threads = 2;
  return settings;
}

struct Solved {
  Mesh mesh;
  Solution solution;
};

// The mesh is made at the same relative size whatever the scene's scale, so that scaled scenes
// have the same elements.
Solved solve_scene(const Scene& scene, Method method, Backend backend, double max_edge) {
  const SolveSettings settings = settings_for(method, backend);
  ClRuntime* runtime = backend == Backend::opencl ? &shared_runtime() : nullptr;
  Solved solved;
  if (method == Method::hierarchical) {
    HierarchicalResult result = solve_hierarchical(scene, settings, runtime);
    solved.mesh = std::move(result.leaves);
    solved.solution = std::move(result.solution);
  } else {
    solved.mesh = build_mesh(scene, max_edge);
    solved.solution = solve(scene, solved.mesh, settings, runtime);
  }
  return solved;
}

double total_power(const Solved& solved) {
  double sum = 0.0;
  for (size_t i = 0; i < solved.mesh.elements.size(); ++i) {
    const glm::dvec3& b = solved.solution.radiosity[i];
    sum += solved.mesh.elements[i].area * (b.x + b.y + b.z);
  }
  return sum;
}

// `actual` (a scene `area_scale` times the reference's area, B `b_scale` times) has the same
// elements and the same B per element, within kAgreement, and the same total power.
void expect_same(const Solved& actual, const Solved& reference, double area_scale, double b_scale,
                 const std::string& what) {
  ASSERT_TRUE(actual.solution.converged) << what << ": " << actual.solution.not_converged_reason;
  ASSERT_TRUE(reference.solution.converged) << what;
  EXPECT_NEAR(total_power(actual) / (area_scale * b_scale), total_power(reference),
              kAgreement * total_power(reference))
      << what;
  ASSERT_EQ(actual.solution.radiosity.size(), reference.solution.radiosity.size()) << what;
  double brightest = 0.0;
  for (const glm::dvec3& b : reference.solution.radiosity) {
    brightest = std::max({brightest, b.x, b.y, b.z});
  }
  for (size_t i = 0; i < reference.solution.radiosity.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double expected = reference.solution.radiosity[i][c];
      const double scale = std::max(std::abs(expected), 1e-3 * brightest);
      ASSERT_NEAR(actual.solution.radiosity[i][c] / b_scale, expected, kAgreement * scale)
          << what << ", element " << i << ", channel " << c;
    }
  }
}

void expect_offset_invariant(Backend backend, Method method) {
  // The Cornell box itself (556 units) and shrunk to a unit box, where a float keeps only
  // 1e-2 of a unit's digits at 1e5 (it came out 7% dark on OpenCL).
  for (const double scale : {1.0, 1.0 / 556.0}) {
    const std::string what = std::string(to_string(method)) + " on " + to_string(backend) +
                             ", scale " + std::to_string(scale);
    const Scene near = transformed(cornell_box(), scale, 0.0);
    const Scene far = transformed(cornell_box(), scale, 1e5);
    const Solved reference = solve_scene(near, method, backend, kMaxEdge * scale);
    const Solved offset = solve_scene(far, method, backend, kMaxEdge * scale);
    expect_same(offset, reference, 1.0, 1.0, what);
    if (scale == 1.0) {
      // In units of 1e-20: areas of 1e-40, below float's normal range (on OpenCL progressive
      // came out 2% dark and hierarchical radiosity half as bright, from 46 leaves).
      const Solved tiny =
          solve_scene(transformed(cornell_box(), 1e-20, 0.0), method, backend, kMaxEdge * 1e-20);
      expect_same(tiny, reference, 1e-40, 1.0, what + ", in units of 1e-20");
    }
    // Positions come back in the scene's own coordinates: the elements lie in its box.
    for (const Element& e : offset.mesh.elements) {
      for (int axis = 0; axis < 3; ++axis) {
        ASSERT_GE(e.centroid[axis], 1e5 - 1e-6) << what;
        ASSERT_LE(e.centroid[axis], 1e5 + 560.0 * scale) << what;
      }
    }
  }
}

void expect_emission_scale_invariant(Backend backend, Method method) {
  const Scene scene = transformed(cornell_box(), 1.0 / 556.0, 0.0);
  const Solved reference = solve_scene(scene, method, backend, kMaxEdge / 556.0);
  for (const double factor : {1e30, 1e-30, 3e38, 1e-300}) {
    const std::string what = std::string(to_string(method)) + " on " + to_string(backend) +
                             ", E times " + std::to_string(factor);
    const Solved scaled =
        solve_scene(with_emission_times(scene, factor), method, backend, kMaxEdge / 556.0);
    expect_same(scaled, reference, 1.0, factor, what);
  }
}

TEST(HardNumerics, OffsetFromOriginLeavesBUnchangedOnCpu) {
  for (const Method method : kCpuMethods) expect_offset_invariant(Backend::cpu, method);
}

TEST(HardNumerics, EmissionUnitsLeaveBUnchangedOnCpu) {
  for (const Method method : kCpuMethods) expect_emission_scale_invariant(Backend::cpu, method);
}

class HardNumericsOpenCl : public OpenClTest {};

TEST_F(HardNumericsOpenCl, OffsetFromOriginLeavesBUnchanged) {
  for (const Method method : kOpenClMethods) expect_offset_invariant(Backend::opencl, method);
}

TEST_F(HardNumericsOpenCl, EmissionUnitsLeaveBUnchanged) {
  for (const Method method : kOpenClMethods) {
    expect_emission_scale_invariant(Backend::opencl, method);
  }
}

// The drawn links of a hierarchical leaf come back in the scene's coordinates too.
TEST(HardNumerics, HierarchicalLinksComeBackInSceneCoordinates) {
  const Scene scene = transformed(cornell_box(), 1.0, 1e5);
  SolveSettings settings = settings_for(Method::hierarchical, Backend::cpu);
  settings.hierarchical.links_of = 0;
  const HierarchicalResult result = solve_hierarchical(scene, settings);
  ASSERT_FALSE(result.links_of_leaf.empty());
  for (const LinkSegment& link : result.links_of_leaf) {
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_GE(std::min(link.receiver[axis], link.sender[axis]), 1e5 - 1e-6);
      EXPECT_LE(std::max(link.receiver[axis], link.sender[axis]), 1e5 + 560.0);
    }
  }
}

// The closed cube of reflectance 1: light never leaves, so B has no finite value.
void expect_no_finite_solution(Backend backend, Method method, const Scene& scene = lit_cube(1.0)) {
  const SolveSettings settings = settings_for(method, backend);
  ClRuntime* runtime = backend == Backend::opencl ? &shared_runtime() : nullptr;
  const std::string what = std::string(to_string(method)) + " on " + to_string(backend);
  try {
    if (method == Method::hierarchical) {
      solve_hierarchical(scene, settings, runtime);
    } else {
      solve(scene, build_mesh(scene, 0.25), settings, runtime);
    }
    ADD_FAILURE() << what << ": solved a system without a finite solution";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no finite solution"), std::string::npos)
        << what << ": " << e.what();
  }
}

TEST(HardNumerics, ClosedRoomOfReflectanceOneHasNoSolutionOnCpu) {
  for (const Method method : kCpuMethods) expect_no_finite_solution(Backend::cpu, method);
}

TEST_F(HardNumericsOpenCl, ClosedRoomOfReflectanceOneHasNoSolution) {
  for (const Method method : kOpenClMethods) expect_no_finite_solution(Backend::opencl, method);
}

// A closed cube of 6 x 30 x 30 tiles of reflectance 1: photons cross many shared edges.
TEST(HardNumerics, LargeClosedRoomOfReflectanceOneHasNoSolution) {
  const Scene cube = lit_cube(1.0);
  Scene tiled = cube;
  tiled.polygons.clear();
  constexpr int kTiles = 30;
  for (const Polygon& face : cube.polygons) {
    const glm::dvec3 o = face.vertices[0], u = face.vertices[1] - o, v = face.vertices[3] - o;
    for (int a = 0; a < kTiles; ++a) {
      for (int b = 0; b < kTiles; ++b) {
        Polygon tile = face;
        const auto at = [&](int da, int db) {
          return o + u * (double(a + da) / kTiles) + v * (double(b + db) / kTiles);
        };
        tile.vertices = {at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
        tiled.polygons.push_back(tile);
      }
    }
  }
  expect_no_finite_solution(Backend::cpu, Method::hierarchical, tiled);
}

// Not every channel needs to reflect everything: one lossless channel is enough.
TEST(HardNumerics, OneLosslessChannelHasNoSolution) {
  Scene scene = lit_cube(0.5);
  for (Material& m : scene.materials) m.reflectance.y = 1.0;
  EXPECT_THROW(solve(scene, build_mesh(scene, 0.5), settings_for(Method::jacobi, Backend::cpu)),
               InputError);
}

// Reflectance 1 where light can leave (an open box) or where nothing emits is solvable.
TEST(HardNumerics, ReflectanceOneSolvesWhereLightLeavesOrNothingEmits) {
  Scene open = lit_cube(1.0);
  open.polygons.pop_back();  // the lamp is face 0
  const Mesh mesh = build_mesh(open, 0.25);
  const Solution solution = solve(open, mesh, settings_for(Method::jacobi, Backend::cpu));
  EXPECT_TRUE(solution.converged) << solution.not_converged_reason;
  Scene dark = lit_cube(1.0, glm::dvec3(0.0));
  const Solution unlit =
      solve(dark, build_mesh(dark, 0.5), settings_for(Method::jacobi, Backend::cpu));
  EXPECT_TRUE(unlit.converged);
}

// The direct solve refuses a singular matrix on its own, without the closedness test before it.
TEST(HardNumerics, DirectSolveRefusesSingularMatrix) {
  const Scene scene = lit_cube(1.0);
  const Mesh mesh = build_mesh(scene, 0.5);
  const SolveSettings settings = settings_for(Method::direct, Backend::cpu);
  const RadiosityProblem problem(scene, mesh, settings.form_factor, nullptr);
  const FormFactorMatrix matrix = build_formfactor_matrix(problem, settings);
  EXPECT_THROW(solve_direct(problem, matrix, settings), InputError);
}

TEST(HardNumerics, CommandLineSaysThereIsNoSolution) {
  TemporaryDirectory folder;
  const std::string obj = (folder.path() / "white.obj").string();
  {
    std::ifstream cube(std::string(RADIOSITY_SCENES_DIR) + "/furnace-cube.obj");
    std::ofstream out(obj);
    for (std::string line; std::getline(cube, line);) {
      if (line.rfind("mtllib", 0) == 0) line = "mtllib white.mtl";
      out << line << "\n";
    }
    std::ofstream(folder.path() / "white.mtl") << "newmtl furnace\nKd 1 1 1\nKe 1 1 1\n";
  }
  const test_run::Run run =
      test_run::run_radiosity({obj, "--max-edge", "0.5", "--method", "direct"}, folder.path());
  EXPECT_EQ(run.exit_code, 2) << run.err;
  const std::vector<std::string> errors = test_run::lines_starting(run.err, "error: ");
  ASSERT_EQ(errors.size(), 1u) << run.err;
  EXPECT_NE(errors[0].find("no finite solution: reflectance 1 in a closed scene"),
            std::string::npos)
      << errors[0];
}

Solution solution_of(std::vector<glm::dvec3> radiosity, double residual = 0.0) {
  Solution solution;
  solution.radiosity = std::move(radiosity);
  solution.converged = true;
  solution.residual = residual;
  return solution;
}

TEST(HardNumerics, CheckRefusesNanInfNegativeAndLargeResiduals) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    Solution solution;
    const char* reason;
  };
  const Case cases[] = {
      {solution_of({glm::dvec3(1.0), glm::dvec3(nan, 1.0, 1.0)}), "NaN or infinite at 1 element"},
      {solution_of({glm::dvec3(inf), glm::dvec3(1.0)}), "NaN or infinite"},
      {solution_of({glm::dvec3(1.0), glm::dvec3(1.0, -1e-3, 1.0)}), "negative at 1 element"},
      {solution_of({glm::dvec3(1.0)}, nan), "the residual nan is above the tolerance"},
      {solution_of({glm::dvec3(1.0)}, 1e-3), "the residual 1.00e-03 is above the tolerance"},
  };
  for (Case c : cases) {
    check_solution(c.solution, 1e-4);
    EXPECT_FALSE(c.solution.converged) << c.reason;
    EXPECT_NE(c.solution.not_converged_reason.find(c.reason), std::string::npos)
        << c.solution.not_converged_reason;
  }
  Solution fine = solution_of({glm::dvec3(1.0), glm::dvec3(0.0, -1e-9, 2.0)}, 1e-5);
  check_solution(fine, 1e-4);
  EXPECT_TRUE(fine.converged) << fine.not_converged_reason;
  Solution capped = solution_of({glm::dvec3(1.0)}, 1e-2);
  capped.converged = false;
  capped.iterations = 7;
  check_solution(capped, 1e-4);
  EXPECT_NE(capped.not_converged_reason.find("7 iterations reached the cap"), std::string::npos)
      << capped.not_converged_reason;
}

// A NaN reflectance (which no scene file can hold) poisons B: never reported as converged.
void expect_nan_not_converged(Backend backend, Method method) {
  Scene scene = lit_cube(0.5);
  scene.materials[0].reflectance.x = std::numeric_limits<double>::quiet_NaN();
  SolveSettings settings = settings_for(method, backend);
  settings.max_iterations = 50;
  ClRuntime* runtime = backend == Backend::opencl ? &shared_runtime() : nullptr;
  const Solution solution = method == Method::hierarchical
                                ? solve_hierarchical(scene, settings, runtime).solution
                                : solve(scene, build_mesh(scene, 0.5), settings, runtime);
  EXPECT_FALSE(solution.converged) << to_string(method);
  EXPECT_FALSE(solution.not_converged_reason.empty()) << to_string(method);
}

TEST(HardNumerics, NanIsNeverConvergedOnCpu) {
  for (const Method method : kCpuMethods) expect_nan_not_converged(Backend::cpu, method);
}

TEST_F(HardNumericsOpenCl, NanIsNeverConverged) {
  for (const Method method : kOpenClMethods) expect_nan_not_converged(Backend::opencl, method);
}

Polygon square(double x0, double z0, double size, double y, int material = 0) {
  Polygon p;
  p.vertices = {{x0, y, z0}, {x0, y, z0 + size}, {x0 + size, y, z0 + size}, {x0 + size, y, z0}};
  p.material = material;
  return p;
}

Scene floor_scene(const std::vector<Polygon>& polygons) {
  Scene scene;
  scene.materials.push_back(Material{"grey", glm::dvec3(0.5), glm::dvec3(0.0)});
  scene.polygons = polygons;
  return scene;
}

TEST(HardNumerics, DuplicatedFloorIsFound) {
  Scene scene = cornell_box();
  EXPECT_EQ(find_coplanar_overlaps(scene).pairs, 0);
  const int copy = static_cast<int>(scene.polygons.size());
  scene.polygons.push_back(scene.polygons[0]);  // the floor
  const CoplanarOverlaps found = find_coplanar_overlaps(scene);
  EXPECT_EQ(found.pairs, 1);
  EXPECT_EQ(found.first, 0);
  EXPECT_EQ(found.second, copy);
  ASSERT_TRUE(coplanar_overlap_warning(scene).has_value());
  EXPECT_NE(coplanar_overlap_warning(scene)->find("1 pair of coplanar polygons overlap"),
            std::string::npos);
}

TEST(HardNumerics, OnlyOverlapsInOnePlaneFacingOneWayAreFound) {
  Polygon flipped = square(0.0, 0.0, 1.0, 0.0);
  std::reverse(flipped.vertices.begin(), flipped.vertices.end());
  // Tiles that share an edge, a back-to-back pair, a parallel plate 1e-3 above: no overlap.
  EXPECT_EQ(find_coplanar_overlaps(floor_scene({square(0, 0, 1, 0), square(1, 0, 1, 0)})).pairs, 0);
  EXPECT_EQ(find_coplanar_overlaps(floor_scene({square(0, 0, 1, 0), flipped})).pairs, 0);
  EXPECT_EQ(find_coplanar_overlaps(floor_scene({square(0, 0, 1, 0), square(0, 0, 1, 1e-3)})).pairs,
            0);
  // A decal inside a tile, and a tile a quarter over it, each overlap the first; far from the
  // origin as well.
  const Scene decals = floor_scene(
      {square(0, 0, 1, 0), square(0.2, 0.2, 0.1, 0), square(0.5, 0.5, 1, 0), square(5, 5, 1, 0)});
  EXPECT_EQ(find_coplanar_overlaps(decals).pairs, 2);
  EXPECT_EQ(find_coplanar_overlaps(transformed(decals, 1.0, 1e5)).pairs, 2);
}

// Many tiles of one floor, each touching its neighbours: none overlaps, and it stays quick.
TEST(HardNumerics, TiledFloorHasNoOverlap) {
  std::vector<Polygon> tiles;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) tiles.push_back(square(i, j, 1.0, 0.0));
  }
  EXPECT_EQ(find_coplanar_overlaps(floor_scene(tiles)).pairs, 0);
}

TEST(HardNumerics, CommandLineWarnsOfDuplicatedFloor) {
  TemporaryDirectory folder;
  const std::string obj = (folder.path() / "floors.obj").string();
  std::ofstream(obj) << "mtllib floors.mtl\nusemtl lamp\nv 0 1 0\nv 0 1 1\nv 1 1 1\nv 1 1 0\n"
                        "f 4 3 2 1\nusemtl grey\nv 0 0 0\nv 0 0 1\nv 1 0 1\nv 1 0 0\n"
                        "f 5 6 7 8\nf 5 6 7 8\n";
  std::ofstream(folder.path() / "floors.mtl")
      << "newmtl lamp\nKd 0\nKe 1 1 1\nnewmtl grey\nKd 0.5\n";
  const test_run::Run run =
      test_run::run_radiosity({obj, "--max-edge", "1", "--visibility-rays", "1"}, folder.path());
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> warnings = test_run::lines_starting(run.err, "warning: ");
  ASSERT_EQ(warnings.size(), 1u) << run.err;
  EXPECT_NE(warnings[0].find("1 pair of coplanar polygons overlap"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("surface 1 at line 13 and surface 2 at line 14"), std::string::npos)
      << warnings[0];
}

}  // namespace
}  // namespace radiosity
