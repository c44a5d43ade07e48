// Element-to-element form factors: the shared point formulas evaluated over receiver samples.
#include "formfactor/element_formfactor.h"

#include "shared/formfactor.h"
#include "util/enum_names.h"

namespace radiosity {

namespace {

constexpr EnumNames<FormFactorKind, 3> kFormFactorNames = {
    {{FormFactorKind::point, "point"},
     {FormFactorKind::disk, "disk"},
     {FormFactorKind::analytic, "analytic"}}};

}  // namespace

const char* to_string(FormFactorKind kind) { return name_of(kFormFactorNames, kind); }

bool parse_form_factor_kind(const std::string& name, FormFactorKind* kind) {
  return value_named(kFormFactorNames, name, kind);
}

double element_form_factor(const Mesh& mesh, const Element& receiver, const Element& sender,
                           const FormFactorSettings& settings) {
  if (receiver.surface == sender.surface) return 0.0;
  ff_vec3 receiver_corners[4], sender_corners[4];
  for (int k = 0; k < receiver.corner_count; ++k) receiver_corners[k] = mesh.corner(receiver, k);
  for (int k = 0; k < sender.corner_count; ++k) sender_corners[k] = mesh.corner(sender, k);
  return ff_element_to_element(receiver_corners, receiver.corner_count, receiver.normal,
                               receiver.centroid, sender_corners, sender.corner_count,
                               sender.normal, sender.centroid, sender.area,
                               static_cast<int>(settings.kind), settings.receiver_samples);
}

}  // namespace radiosity
