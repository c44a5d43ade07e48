// Solver settings: method, backend, form factors, visibility, convergence.
#include "solve/settings.h"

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

}  // namespace radiosity
