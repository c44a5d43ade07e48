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

namespace {

// The centroids of the uniform n x n subdivision: n^2 equal sub-quads of a quad, or the n^2
// equal sub-triangles (n(n+1)/2 upright, n(n-1)/2 inverted) of a triangle.
template <typename Visit>
void for_each_receiver_sample(const Mesh& mesh, const Element& e, int n, Visit visit) {
  const glm::dvec3 c0 = mesh.corner(e, 0), c1 = mesh.corner(e, 1), c2 = mesh.corner(e, 2);
  if (e.corner_count == 4) {
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) visit(mesh.point_on(e, (a + 0.5) / n, (b + 0.5) / n));
    }
    return;
  }
  const auto at = [&](double i, double j) { return c0 + (c1 - c0) * (i / n) + (c2 - c0) * (j / n); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; i + j < n; ++j) {
      visit(at(i + 1.0 / 3.0, j + 1.0 / 3.0));
      if (i + j < n - 1) visit(at(i + 2.0 / 3.0, j + 2.0 / 3.0));
    }
  }
}

double point_to_sender(const Mesh& mesh, const glm::dvec3& x, const glm::dvec3& n_r,
                       const Element& sender, FormFactorKind kind) {
  switch (kind) {
    case FormFactorKind::point:
      return ff_point(x, n_r, sender.centroid, sender.normal, sender.area);
    case FormFactorKind::disk:
      return ff_disk(x, n_r, sender.centroid, sender.normal, sender.area);
    case FormFactorKind::analytic: {
      ff_vec3 corners[FF_MAX_POLYGON_CORNERS];
      for (int k = 0; k < sender.corner_count; ++k) corners[k] = mesh.corner(sender, k);
      return ff_polygon(x, n_r, corners, sender.corner_count, sender.normal);
    }
  }
  return 0.0;
}

}  // namespace

double element_form_factor(const Mesh& mesh, const Element& receiver, const Element& sender,
                           const FormFactorSettings& settings) {
  if (receiver.surface == sender.surface) return 0.0;
  // Cheap rejection: the sender entirely below the receiver's plane or the receiver entirely
  // behind the sender's plane sees nothing.
  bool sender_above = false, receiver_in_front = false;
  for (int k = 0; k < sender.corner_count; ++k) {
    sender_above |= dot(receiver.normal, mesh.corner(sender, k) - receiver.centroid) > 0.0;
  }
  for (int k = 0; k < receiver.corner_count; ++k) {
    receiver_in_front |= dot(sender.normal, mesh.corner(receiver, k) - sender.centroid) > 0.0;
  }
  if (!sender_above || !receiver_in_front) return 0.0;

  if (settings.receiver_samples <= 1) {
    return point_to_sender(mesh, receiver.centroid, receiver.normal, sender, settings.kind);
  }
  double sum = 0.0;
  int count = 0;
  for_each_receiver_sample(mesh, receiver, settings.receiver_samples, [&](const glm::dvec3& x) {
    sum += point_to_sender(mesh, x, receiver.normal, sender, settings.kind);
    ++count;
  });
  return sum / count;
}

}  // namespace radiosity
