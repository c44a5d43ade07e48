// RadiosityProblem: per-element E, rho and area, and the coupling F_ij V_ij between elements.
#include "solve/problem.h"

#include <cmath>

namespace radiosity {

RadiosityProblem::RadiosityProblem(const Scene& scene, const Mesh& mesh,
                                   const FormFactorSettings& form_factor,
                                   const ElementVisibility* visibility)
    : mesh(mesh), form_factor(form_factor), visibility(visibility) {
  for (const Element& e : mesh.elements) {
    const Material& m = scene.material_of(scene.polygons[e.surface]);
    emission.push_back(m.emission);
    reflectance.push_back(m.reflectance);
    area.push_back(e.area);
    emitted_power_ += e.area * (m.emission.x + m.emission.y + m.emission.z);
  }
}

double RadiosityProblem::relative_power(const std::vector<glm::dvec3>& per_element) const {
  if (emitted_power_ <= 0.0) return 0.0;
  double sum = 0.0;
  for (size_t i = 0; i < per_element.size(); ++i) {
    const glm::dvec3& x = per_element[i];
    sum += area[i] * (std::abs(x.x) + std::abs(x.y) + std::abs(x.z));
  }
  return sum / emitted_power_;
}

double RadiosityProblem::coupling(size_t receiver, size_t sender) const {
  const double f =
      element_form_factor(mesh, mesh.elements[receiver], mesh.elements[sender], form_factor);
  if (f <= 0.0 || !visibility) return f;
  return f * visibility->between(static_cast<int>(receiver), static_cast<int>(sender));
}

std::pair<double, double> RadiosityProblem::coupling_pair(size_t a, size_t b) const {
  const Element& ea = mesh.elements[a];
  const Element& eb = mesh.elements[b];
  const double f_ab = element_form_factor(mesh, ea, eb, form_factor);
  const double f_ba = element_form_factor(mesh, eb, ea, form_factor);
  if ((f_ab <= 0.0 && f_ba <= 0.0) || !visibility) return {f_ab, f_ba};
  const double v = visibility->between(static_cast<int>(a), static_cast<int>(b));
  return {f_ab * v, f_ba * v};
}

}  // namespace radiosity
