// RadiosityProblem: per-element E, rho and area, and the coupling F_ij V_ij between elements.
#include "solve/problem.h"

#include "formfactor/near_field.h"
#include "util/parallel_for.h"

namespace radiosity {

RadiosityProblem::RadiosityProblem(const Scene& scene, const Mesh& mesh,
                                   const FormFactorSettings& form_factor,
                                   const ElementVisibility* visibility, int threads)
    : mesh(mesh), form_factor(form_factor), visibility(visibility) {
  for (const Element& e : mesh.elements) {
    const Material& m = scene.material_of(scene.polygons[e.surface]);
    emission.push_back(m.emission);
    reflectance.push_back(m.reflectance);
    area.push_back(e.area);
    emitted_power_ += e.area * (m.emission.x + m.emission.y + m.emission.z);
  }
  const NearFieldIndex near_field(mesh);
  near_scale.assign(mesh.elements.size(), 1.0);
  parallel_for(mesh.elements.size(), threads, 16, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) near_scale[i] = near_field.scale(i, form_factor);
  });
}

bool RadiosityProblem::grey() const {
  const auto is_grey = [](const glm::dvec3& x) { return x.x == x.y && x.y == x.z; };
  for (size_t i = 0; i < size(); ++i) {
    if (!is_grey(reflectance[i]) || !is_grey(emission[i])) return false;
  }
  return true;
}

double RadiosityProblem::coupling(size_t receiver, size_t sender) const {
  const double f =
      full_matrix_form_factor(mesh, receiver, sender, form_factor, near_scale[receiver]);
  if (f <= 0.0 || !visibility) return f;
  return f * visibility->between(static_cast<int>(receiver), static_cast<int>(sender));
}

std::pair<double, double> RadiosityProblem::coupling_pair(size_t a, size_t b) const {
  const double f_ab = full_matrix_form_factor(mesh, a, b, form_factor, near_scale[a]);
  const double f_ba = full_matrix_form_factor(mesh, b, a, form_factor, near_scale[b]);
  if ((f_ab <= 0.0 && f_ba <= 0.0) || !visibility) return {f_ab, f_ba};
  const double v = visibility->between(static_cast<int>(a), static_cast<int>(b));
  return {f_ab * v, f_ba * v};
}

}  // namespace radiosity
