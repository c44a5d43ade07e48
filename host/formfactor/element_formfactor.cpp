// Element-to-element form factors: the shared point formulas evaluated over receiver samples.
#include "formfactor/element_formfactor.h"

#include "shared/formfactor.h"
#include "shared/pair_formfactor.h"
#include "util/enum_names.h"

namespace radiosity {

namespace {

struct Corners {
  ff_vec3 at[4];
};

Corners corners_of(const Mesh& mesh, const Element& e) {
  Corners c;
  for (int k = 0; k < e.corner_count; ++k) c.at[k] = mesh.corner(e, k);
  return c;
}

bool near_pair(const Mesh& mesh, const Element& a, const Element& b) {
  const Corners ca = corners_of(mesh, a), cb = corners_of(mesh, b);
  return ff_near_pair(ca.at, a.corner_count, a.centroid, cb.at, b.corner_count, b.centroid);
}

double reciprocal_form_factor(const Mesh& mesh, size_t receiver, size_t sender,
                              const FormFactorSettings& settings) {
  const Element& r = mesh.elements[receiver];
  const Element& s = mesh.elements[sender];
  const Corners cr = corners_of(mesh, r), cs = corners_of(mesh, s);
  return ff_reciprocal_form_factor(cr.at, r.corner_count, r.normal, r.centroid, r.area,
                                   static_cast<int>(receiver), cs.at, s.corner_count, s.normal,
                                   s.centroid, s.area, static_cast<int>(sender),
                                   static_cast<int>(settings.kind), settings.receiver_samples);
}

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

double full_matrix_form_factor(const Mesh& mesh, size_t receiver, size_t sender,
                               const FormFactorSettings& settings, double receiver_scale) {
  const Element& r = mesh.elements[receiver];
  const Element& s = mesh.elements[sender];
  if (r.surface == s.surface) return 0.0;
  if (!near_pair(mesh, r, s)) return element_form_factor(mesh, r, s, settings);
  return reciprocal_form_factor(mesh, receiver, sender, settings) * receiver_scale;
}

}  // namespace radiosity
