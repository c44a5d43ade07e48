// RadiosityProblem: per-element E, rho and area, and the coupling F_ij V_ij between elements.
#pragma once

#include <glm/vec3.hpp>
#include <memory>
#include <vector>

#include "formfactor/element_formfactor.h"
#include "mesh/mesh.h"
#include "scene/scene.h"
#include "solve/radiance.h"
#include "visibility/visibility.h"

namespace radiosity {

struct RadiosityProblem {
  // `threads` take the near-field scales (0: every hardware thread).
  RadiosityProblem(const Scene& scene, const Mesh& mesh, const FormFactorSettings& form_factor,
                   const ElementVisibility* visibility, int threads = 0);

  size_t size() const { return area.size(); }
  // Total emitted power sum(A E) over the three channels; the scale of every residual.
  double emitted_power() const { return emitted_power_; }
  // Power-weighted size of a per-element quantity (solve/radiance.h) relative to the emitted
  // power: sum_i A_i (|x_i| + |y_i| + |z_i|) / emitted_power (0 for a scene that emits nothing).
  template <typename Radiance>
  double relative_power(const std::vector<Radiance>& per_element) const {
    if (emitted_power_ <= 0.0) return 0.0;
    double sum = 0.0;
    for (size_t i = 0; i < per_element.size(); ++i) sum += area[i] * magnitude_sum(per_element[i]);
    return sum / emitted_power_;
  }
  // Whether every element's rho and E have three equal channels: then so has B, and one
  // channel can be solved for all three.
  bool grey() const;

  // Whether the element reflects light (rho > 0 in some channel). One that does not keeps
  // B = E whatever it receives, so its row of K is never used.
  bool reflects(size_t i) const {
    return reflectance[i].x > 0.0 || reflectance[i].y > 0.0 || reflectance[i].z > 0.0;
  }

  // F from receiver to sender (full_matrix_form_factor) times their visibility.
  double coupling(size_t receiver, size_t sender) const;
  // Both directions of one pair with one visibility test: {F_ab V, F_ba V}.
  std::pair<double, double> coupling_pair(size_t a, size_t b) const;

  const Mesh& mesh;
  FormFactorSettings form_factor;
  const ElementVisibility* visibility;  // null: nothing occludes
  std::vector<glm::dvec3> emission;
  std::vector<glm::dvec3> reflectance;
  std::vector<double> area;
  std::vector<double> near_scale;  // NearFieldIndex::scale of each element

 private:
  double emitted_power_ = 0.0;
};

}  // namespace radiosity
