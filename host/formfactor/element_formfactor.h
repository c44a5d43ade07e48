// Element-to-element form factors: the shared point formulas evaluated over receiver samples.
#pragma once

#include <cstddef>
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
  // factors are averaged; 1 evaluates at the receiver's centroid only. The near pairs of the
  // full-matrix methods take it as the least Gauss points per side of their quadrature.
  int receiver_samples = 1;
};

// F from receiver to sender (energy leaving the receiver that arrives at the sender), without
// occlusion. Elements on the same input polygon are coplanar and give 0.
double element_form_factor(const Mesh& mesh, const Element& receiver, const Element& sender,
                           const FormFactorSettings& settings);

// The full-matrix methods' form factors (pair_formfactor.h): far pairs as element_form_factor;
// pairs in each other's near field by one quadrature over the smaller element, reciprocal
// (A_r F_rs = A_s F_sr), times the receiver's near-field scale, which keeps each row's sum of
// element_form_factor (1 in a closed room; formfactor/near_field.h finds the scales).

// F from receiver to sender, given the receiver's near-field scale.
double full_matrix_form_factor(const Mesh& mesh, size_t receiver, size_t sender,
                               const FormFactorSettings& settings, double receiver_scale);

}  // namespace radiosity
