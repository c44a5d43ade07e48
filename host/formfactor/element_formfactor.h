// Element-to-element form factors: the shared point formulas evaluated over receiver samples.
#pragma once

#include <string>

#include "mesh/mesh.h"

namespace radiosity {

// Numbered as FF_KIND_* of formfactor.h, which kernels receive.
enum class FormFactorKind { point = 0, disk = 1, analytic = 2 };

const char* to_string(FormFactorKind kind);
// Returns false for a name that is not one of point, disk, analytic.
bool parse_form_factor_kind(const std::string& name, FormFactorKind* kind);

struct FormFactorSettings {
  FormFactorKind kind = FormFactorKind::analytic;
  // The receiver is sampled at n x n points (sub-element centroids) and the point-to-sender
  // factors are averaged; 1 evaluates at the receiver's centroid only.
  int receiver_samples = 1;
};

// F from receiver to sender (energy leaving the receiver that arrives at the sender), without
// occlusion. Elements on the same input polygon are coplanar and give 0.
double element_form_factor(const Mesh& mesh, const Element& receiver, const Element& sender,
                           const FormFactorSettings& settings);

}  // namespace radiosity
