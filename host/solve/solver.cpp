// Solving: mesh + scene + settings -> radiosity per element, by the chosen method and backend.
#include "solve/solver.h"

#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>

#include "mesh/hierarchy.h"
#include "solve/cpu/hierarchical.h"
#include "solve/cpu/methods.h"
#include "solve/finite_solution.h"
#include "solve/hierarchy_memory.h"
#include "solve/opencl/hierarchical_opencl.h"
#include "solve/opencl/opencl_solver.h"
#include "solve/scene_normalization.h"
#include "solve/skipped_effects.h"
#include "solve/solution_check.h"
#include "util/clock.h"
#include "util/input_error.h"
#include "visibility/bvh.h"
#include "visibility/pair_occluders.h"

namespace radiosity {

namespace {

// Why B = E exactly, when no light can be carried or no surface carries it.
std::optional<SkippedEffect> no_interreflection(const Scene& scene) {
  bool reflects = false, emits = false;
  for (const Polygon& p : scene.polygons) {
    const Material& m = scene.material_of(p);
    reflects |= m.reflectance.x > 0.0 || m.reflectance.y > 0.0 || m.reflectance.z > 0.0;
    emits |= m.emits();
  }
  if (reflects && emits) return std::nullopt;
  return SkippedEffect{"interreflection", emits ? "every reflectance is zero" : "nothing emits"};
}

void add(std::vector<SkippedEffect>& skipped, const std::optional<SkippedEffect>& effect) {
  if (effect) skipped.push_back(*effect);
}

// solve() on the normalized scene and mesh.
Solution solve_normalized(const Scene& scene, const Mesh& mesh, const SolveSettings& settings,
                          ClRuntime* runtime) {
  if (settings.backend == Backend::opencl &&
      (settings.method == Method::gauss_seidel || settings.method == Method::direct)) {
    throw InputError("--backend opencl", std::string("the ") + to_string(settings.method) +
                                             " method runs on the CPU only; use jacobi or "
                                             "progressive on OpenCL");
  }
  if (settings.method == Method::hierarchical) {
    throw std::logic_error("hierarchical radiosity makes its own elements: use solve_hierarchical");
  }
  if (settings.method == Method::direct && mesh.elements.size() > kMaxDirectElements) {
    throw InputError("--method direct",
                     "the direct solve is for checks on small scenes: " +
                         std::to_string(mesh.elements.size()) + " elements is more than " +
                         std::to_string(kMaxDirectElements) + "; use jacobi or gauss-seidel");
  }
  const auto setup_start = std::chrono::steady_clock::now();
  std::vector<SkippedEffect> skipped;
  const std::unique_ptr<PolygonBvh> bvh = occlusion_bvh(scene, settings, skipped);
  require_finite_solution(scene, settings, bvh.get());
  // The OpenCL backend traces its rays on the device from the BVH alone.
  std::unique_ptr<PairOccluders> occluders;
  std::unique_ptr<ElementVisibility> visibility;
  if (bvh && settings.backend == Backend::cpu) {
    if (settings.skip_unneeded_effects) {
      occluders = std::make_unique<PairOccluders>(scene.polygons, *bvh);
    }
    visibility = std::make_unique<ElementVisibility>(mesh, *bvh, settings.visibility_rays,
                                                     occluders.get());
  }

  const RadiosityProblem problem(scene, mesh, settings.form_factor, visibility.get(),
                                 settings.threads);
  const double setup_seconds = seconds_since(setup_start);
  const auto start = std::chrono::steady_clock::now();
  Solution solution;
  const std::optional<SkippedEffect> no_light =
      settings.skip_unneeded_effects ? no_interreflection(scene) : std::nullopt;
  if (no_light) {
    skipped.push_back(*no_light);
    solution.radiosity = problem.emission;
    solution.converged = true;
  } else if (settings.backend == Backend::opencl) {
    if (!runtime) throw std::logic_error("the OpenCL backend needs a runtime");
    solution = solve_opencl(*runtime, problem, bvh.get(), settings);
  } else if (settings.method == Method::progressive) {
    solution = solve_progressive(problem, settings);
    solution.timings_s["solve"] = seconds_since(start);
  } else {
    const FormFactorMatrix matrix = build_formfactor_matrix(problem, settings);
    const double matrix_seconds = seconds_since(start);
    const auto solve_start = std::chrono::steady_clock::now();
    if (settings.method == Method::jacobi) {
      solution = solve_jacobi(problem, matrix, settings);
    } else if (settings.method == Method::gauss_seidel) {
      solution = solve_gauss_seidel(problem, matrix, settings);
    } else {
      solution = solve_direct(problem, matrix, settings);
    }
    solution.timings_s["form_factors"] = matrix_seconds;
    solution.timings_s["solve"] = seconds_since(solve_start);
    solution.links = matrix.nonzero;
  }
  if (!no_light && settings.backend == Backend::cpu && settings.skip_unneeded_effects) {
    if (visibility) {
      add(skipped, unoccluded_pairs(visibility->pairs_unoccluded(), visibility->pairs_tested(),
                                    "element pair tests"));
    }
    add(skipped, black_receivers(problem));
    if (settings.method == Method::progressive) add(skipped, grey_channels(problem));
  }
  solution.skipped = std::move(skipped);
  // The BVH, the solution check, the shafts and the elements' near-field scales (RadiosityProblem).
  solution.timings_s["setup"] = setup_seconds;
  return solution;
}

// solve_hierarchical() on the normalized scene.
HierarchicalResult solve_hierarchical_normalized(const Scene& scene, const SolveSettings& settings,
                                                 ClRuntime* runtime) {
  std::vector<SkippedEffect> skipped;
  const std::unique_ptr<PolygonBvh> bvh = occlusion_bvh(scene, settings, skipped);
  require_finite_solution(scene, settings, bvh.get());
  HierarchicalResult result;
  const std::optional<SkippedEffect> no_light =
      settings.skip_unneeded_effects ? no_interreflection(scene) : std::nullopt;
  if (no_light) {
    skipped.push_back(*no_light);
    const Hierarchy roots(scene);
    result.leaves = leaf_mesh(roots);
    result.solution.radiosity = leaf_radiosity(roots);
    result.solution.converged = true;
    result.stats.nodes = result.stats.leaves = static_cast<long long>(roots.size());
  } else if (settings.backend == Backend::opencl) {
    if (!runtime) throw std::logic_error("the OpenCL backend needs a runtime");
    require_hierarchy_memory(scene, settings.hierarchical, runtime->device().global_memory,
                             runtime->device().name.c_str());
    result = solve_hierarchical_opencl(*runtime, scene, bvh.get(), settings,
                                       device_capacity(settings.hierarchical));
  } else {
    require_hierarchy_memory(scene, settings.hierarchical, 0, "");
    result = solve_hierarchical_cpu(scene, bvh.get(), settings);
  }
  // The solver's own skips (the CPU's links without rays) follow the scene's.
  std::vector<SkippedEffect>& reported = result.solution.skipped;
  reported.insert(reported.begin(), skipped.begin(), skipped.end());
  return result;
}

}  // namespace

std::unique_ptr<PolygonBvh> occlusion_bvh(const Scene& scene, const SolveSettings& settings,
                                          std::vector<SkippedEffect>& skipped) {
  if (settings.visibility_rays == 0) {
    skipped.push_back({"visibility", "--visibility-rays 0: no occlusion test"});
    return nullptr;
  }
  if (settings.skip_unneeded_effects && !polygons_can_occlude(scene)) {
    skipped.push_back({"visibility", "no polygon can hide one from another (convex enclosure)"});
    return nullptr;
  }
  return std::make_unique<PolygonBvh>(scene.polygons);
}

Solution solve(const Scene& scene, const Mesh& mesh, const SolveSettings& settings,
               ClRuntime* runtime) {
  const SceneNormalization normalization(scene);
  SolveSettings normalized_settings = settings;
  if (settings.on_iteration) {
    normalized_settings.on_iteration = [&](const Mesh&, const std::vector<glm::dvec3>& b) {
      std::vector<glm::dvec3> restored = b;
      normalization.restore(restored);
      settings.on_iteration(mesh, restored);
    };
  }
  Solution solution = solve_normalized(normalization.normalized(scene),
                                       normalization.normalized(mesh), normalized_settings,
                                       runtime);
  normalization.restore(solution);
  check_solution(solution, settings.tolerance);
  return solution;
}

HierarchicalResult solve_hierarchical(const Scene& scene, const SolveSettings& settings,
                                      ClRuntime* runtime) {
  const SceneNormalization normalization(scene);
  SolveSettings normalized_settings = settings;
  if (settings.on_iteration) {
    normalized_settings.on_iteration = [&](const Mesh& leaves, const std::vector<glm::dvec3>& b) {
      Mesh restored_leaves = leaves;
      std::vector<glm::dvec3> restored = b;
      normalization.restore(restored_leaves);
      normalization.restore(restored);
      settings.on_iteration(restored_leaves, restored);
    };
  }
  HierarchicalResult result = solve_hierarchical_normalized(normalization.normalized(scene),
                                                            normalized_settings, runtime);
  normalization.restore(result);
  check_solution(result.solution, settings.tolerance);
  return result;
}

}  // namespace radiosity
