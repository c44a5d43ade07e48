// Element-to-element form factors: the shared point formulas evaluated over receiver samples.
#include "formfactor/element_formfactor.h"

#include "formfactor/formfactor.h"

namespace radiosity {

const char* to_string(FormFactorKind kind) {
  switch (kind) {
    case FormFactorKind::point:
      return "point";
    case FormFactorKind::disk:
      return "disk";
    case FormFactorKind::analytic:
      return "analytic";
  }
  return "?";
}

bool parse_form_factor_kind(const std::string& name, FormFactorKind* kind) {
  for (FormFactorKind k : {FormFactorKind::point, FormFactorKind::disk, FormFactorKind::analytic}) {
    if (name == to_string(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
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
