// Solver settings: method, backend, form factors, visibility, convergence.
#include "solve/settings.h"

#include <algorithm>
#include <cmath>

namespace radiosity {

const char* to_string(Method method) {
  switch (method) {
    case Method::jacobi:
      return "jacobi";
    case Method::gauss_seidel:
      return "gauss-seidel";
    case Method::progressive:
      return "progressive";
    case Method::direct:
      return "direct";
    case Method::hierarchical:
      return "hierarchical";
  }
  return "?";
}

bool parse_method(const std::string& name, Method* method) {
  for (Method m : {Method::jacobi, Method::gauss_seidel, Method::progressive, Method::direct,
                   Method::hierarchical}) {
    if (name == to_string(m)) {
      *method = m;
      return true;
    }
  }
  return false;
}

const char* to_string(Backend backend) { return backend == Backend::cpu ? "cpu" : "opencl"; }

bool parse_backend(const std::string& name, Backend* backend) {
  for (Backend b : {Backend::cpu, Backend::opencl}) {
    if (name == to_string(b)) {
      *backend = b;
      return true;
    }
  }
  return false;
}

double max_reflectance(const std::vector<glm::dvec3>& reflectance) {
  double most = 0.0;
  for (const glm::dvec3& rho : reflectance) most = std::max({most, rho.x, rho.y, rho.z});
  return most;
}

int iteration_cap(const SolveSettings& settings, int base, double max_reflectance) {
  return settings.max_iterations > 0
             ? settings.max_iterations
             : default_iteration_cap(base, max_reflectance, settings.tolerance);
}

int default_iteration_cap(int base, double max_reflectance, double tolerance) {
  const double most = static_cast<double>(base) * kMaxDefaultCapFactor;
  const double escape = 1.0 - std::clamp(max_reflectance, 0.0, 1.0);
  const double needed = 2.0 * std::log(1.0 / std::clamp(tolerance, 1e-300, 0.5)) / escape;
  return static_cast<int>(std::clamp(std::ceil(needed), static_cast<double>(base), most));
}

}  // namespace radiosity
