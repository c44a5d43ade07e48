// Solver settings: method, backend, form factors, visibility, convergence.
#include "solve/settings.h"

#include <algorithm>
#include <cmath>

#include "util/enum_names.h"

namespace radiosity {

namespace {

constexpr EnumNames<Method, 5> kMethodNames = {{{Method::jacobi, "jacobi"},
                                                {Method::gauss_seidel, "gauss-seidel"},
                                                {Method::progressive, "progressive"},
                                                {Method::direct, "direct"},
                                                {Method::hierarchical, "hierarchical"}}};
constexpr EnumNames<Backend, 2> kBackendNames = {
    {{Backend::cpu, "cpu"}, {Backend::opencl, "opencl"}}};

}  // namespace

const char* to_string(Method method) { return name_of(kMethodNames, method); }

bool parse_method(const std::string& name, Method* method) {
  return value_named(kMethodNames, name, method);
}

constexpr EnumNames<Clustering, 3> kClusteringNames = {
    {{Clustering::automatic, "auto"}, {Clustering::on, "on"}, {Clustering::off, "off"}}};

const char* to_string(Clustering clustering) { return name_of(kClusteringNames, clustering); }

bool parse_clustering(const std::string& name, Clustering* clustering) {
  return value_named(kClusteringNames, name, clustering);
}

const char* to_string(Backend backend) { return name_of(kBackendNames, backend); }

bool parse_backend(const std::string& name, Backend* backend) {
  return value_named(kBackendNames, name, backend);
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
