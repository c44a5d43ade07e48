// ResidentSolve: a hierarchical solve kept between changes of the scene's lights and materials.
#include "solve/resident_solve.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "solve/finite_solution.h"
#include "solve/hierarchy_memory.h"
#include "solve/solution_check.h"
#include "solve/solver.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

bool in_range(const glm::dvec3& v, double low, double high) {
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(v[c]) || v[c] < low || v[c] > high) return false;
  }
  return true;
}

}  // namespace

ResidentSolve::ResidentSolve(Scene scene, const SolveSettings& settings, ClRuntime* runtime)
    : scene_(std::move(scene)),
      settings_(settings),
      runtime_(runtime),
      normalization_(scene_),
      normalized_(normalization_.normalized(scene_)) {
  if (settings_.method != Method::hierarchical) {
    throw InputError("radiosity serve", std::string("keeps a hierarchy resident: --method ") +
                                            to_string(settings_.method) +
                                            " cannot be served; use --method hierarchical");
  }
  bvh_ = occlusion_bvh(normalized_, settings_, skipped_);
  require_finite_solution(normalized_, settings_, bvh_.get());
  if (settings_.backend == Backend::opencl) {
    if (!runtime_) throw std::logic_error("the OpenCL backend needs a runtime");
    require_hierarchy_memory(normalized_, settings_.hierarchical, runtime_->device().global_memory,
                             runtime_->device().name.c_str());
    solver_ = std::make_unique<HierarchicalOpenclSolver>(
        *runtime_, normalized_, bvh_.get(), settings_, device_capacity(settings_.hierarchical));
    return;
  }
  require_hierarchy_memory(normalized_, settings_.hierarchical, 0, "");
  solver_ = std::make_unique<HierarchicalCpuSolver>(normalized_, bvh_.get(), settings_);
}

ResidentSolve::~ResidentSolve() = default;

void ResidentSolve::set_material(size_t index, const Material& material) {
  const std::string where = "material " + std::to_string(index);
  if (index >= scene_.materials.size()) {
    throw InputError(where,
                     "no such material: the scene has " + std::to_string(scene_.materials.size()));
  }
  if (!in_range(material.reflectance, 0.0, 1.0)) {
    throw InputError(where, "reflectance must be three numbers from 0 to 1");
  }
  if (!in_range(material.emission, 0.0, HUGE_VAL)) {
    throw InputError(where, "emission must be three finite numbers of 0 or more");
  }
  Material normalized = material;
  normalized.emission /= normalization_.emission_unit;
  const Material before = normalized_.materials[index];
  normalized_.materials[index] = normalized;
  try {
    require_finite_solution(normalized_, settings_, bvh_.get());
  } catch (...) {
    normalized_.materials[index] = before;
    throw;
  }
  scene_.materials[index] = material;
  solver_->set_materials(normalized_);
}

const HierarchicalResult& ResidentSolve::solve(
    const std::function<void(long long, double)>& progress_step) {
  solver_->set_progress_step(progress_step);
  HierarchicalResult result = solver_->solve(LeafMesh::when_grown);
  // The solver makes a leaf mesh when its tree is new to it: grown, or built again for other
  // emitters (HierarchicalCpuSolver::set_materials).
  if (leaves_version_ == 0 || !result.leaves.elements.empty()) {
    normalization_.restore(result.leaves);
    ++leaves_version_;
  } else {
    result.leaves = std::move(last_.leaves);
  }
  result.solution.skipped = skipped_;
  normalization_.restore(result.solution);
  check_solution(result.solution, settings_.tolerance);
  last_ = std::move(result);
  return last_;
}

}  // namespace radiosity
