// Solver settings: method, backend, form factors, visibility, convergence.
#pragma once

#include <functional>
#include <string>

#include "formfactor/element_formfactor.h"
#include "visibility/visibility.h"

namespace radiosity {

enum class Method { jacobi, gauss_seidel, progressive, direct };
enum class Backend { cpu, opencl };

const char* to_string(Method method);
bool parse_method(const std::string& name, Method* method);
const char* to_string(Backend backend);
bool parse_backend(const std::string& name, Backend* backend);

// Convergence: stop when the unconverged power (residual or unshot) falls below this fraction
// of the emitted power.
constexpr double kDefaultTolerance = 1e-4;
// Iteration caps when the user gives none: sweeps for Jacobi and Gauss-Seidel, shots per
// element for progressive refinement.
constexpr int kDefaultMaxSweeps = 1000;
constexpr int kDefaultMaxShotsPerElement = 100;
// The direct dense solve is O(n^3): a check for small scenes, refused above this size.
constexpr int kMaxDirectElements = 6000;

struct SolveSettings {
  Method method = Method::jacobi;
  Backend backend = Backend::cpu;
  std::string device;  // OpenCL device: index or name part; empty: RADIOSITY_DEVICE or default
  FormFactorSettings form_factor;
  int visibility_rays = kDefaultVisibilityRays;  // 0: no occlusion test
  double tolerance = kDefaultTolerance;
  int max_iterations = 0;  // 0: the method's default cap
  int threads = 0;         // 0: every hardware thread
  // Called now and then with a one-line status ("sweep 12, residual 3.1e-04").
  std::function<void(const std::string&)> progress;
};

}  // namespace radiosity
