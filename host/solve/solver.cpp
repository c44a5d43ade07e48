// Solving: mesh + scene + settings -> radiosity per element, by the chosen method and backend.
#include "solve/solver.h"

#include <chrono>
#include <memory>

#include "scene/input_error.h"
#include "solve/cpu/methods.h"
#include "solve/opencl/opencl_solver.h"
#include "visibility/bvh.h"

namespace radiosity {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Solution solve(const Scene& scene, const Mesh& mesh, const SolveSettings& settings,
               ClRuntime* runtime) {
  if (settings.backend == Backend::opencl &&
      (settings.method == Method::gauss_seidel || settings.method == Method::direct)) {
    throw InputError("--backend opencl", std::string("the ") + to_string(settings.method) +
                                             " method runs on the CPU only; use jacobi or "
                                             "progressive on OpenCL");
  }
  if (settings.method == Method::direct && mesh.elements.size() > kMaxDirectElements) {
    throw InputError("--method direct",
                     "the direct solve is for checks on small scenes: " +
                         std::to_string(mesh.elements.size()) + " elements is more than " +
                         std::to_string(kMaxDirectElements) + "; use jacobi or gauss-seidel");
  }
  std::vector<SkippedEffect> skipped;
  std::unique_ptr<PolygonBvh> bvh;
  std::unique_ptr<ElementVisibility> visibility;
  if (settings.visibility_rays == 0) {
    skipped.push_back({"visibility", "--visibility-rays 0: no occlusion test"});
  } else if (!polygons_can_occlude(scene)) {
    skipped.push_back({"visibility", "no polygon can hide one from another (convex enclosure)"});
  } else {
    bvh = std::make_unique<PolygonBvh>(scene.polygons);
    visibility = std::make_unique<ElementVisibility>(mesh, *bvh, settings.visibility_rays);
  }
  bool reflects = false, emits = false;
  for (const Polygon& p : scene.polygons) {
    const Material& m = scene.material_of(p);
    reflects |= m.reflectance.x > 0.0 || m.reflectance.y > 0.0 || m.reflectance.z > 0.0;
    emits |= m.emits();
  }

  const RadiosityProblem problem(scene, mesh, settings.form_factor, visibility.get());
  const auto start = std::chrono::steady_clock::now();
  Solution solution;
  if (!reflects || !emits) {
    // B = E exactly: no light to carry, or no surface to carry it.
    skipped.push_back({"interreflection", emits ? "every reflectance is zero" : "nothing emits"});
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
  solution.skipped = std::move(skipped);
  return solution;
}

}  // namespace radiosity
