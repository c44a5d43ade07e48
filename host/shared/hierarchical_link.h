// Per-link formulas of hierarchical radiosity (the form factor of a link, the refinement
// oracle), written once in the common subset of C++ and OpenCL C.
//
// The CPU solver (solve/cpu/hierarchical.cpp) and the kernels of a device version evaluate the
// same expressions, so they decide the same refinements. The including code provides ff_real,
// ff_vec3 and FF_FN (formfactor.h, which kernels receive first).
#ifndef RADIOSITY_HIERARCHICAL_LINK_H
#define RADIOSITY_HIERARCHICAL_LINK_H

#include "shared/formfactor.h"

#ifndef __OPENCL_VERSION__
namespace radiosity {
#endif

// A corner closer than this fraction of the larger node's side (square root of its area) to the
// other node's plane lies on that plane: corners on an edge two polygons share are rounded to
// either side of it, and must not make the pair straddle.
#define HR_PLANE_TOLERANCE ((ff_real)1e-6)
// The same in units of the coordinates' magnitude: a device that holds nodes in float rounds a
// corner on a shared edge by about 1e-7 of its distance from the origin (and its normal by
// 1e-7), far beyond 1e-6 of a small node's side; this keeps such corners on the plane for both
// precisions, so the CPU and the device take the same branch.
#define HR_ROUNDING_TOLERANCE ((ff_real)1e-5)

// The tolerance of the plane tests between two nodes (centroids c, areas A).
FF_FN ff_real hr_plane_tolerance(ff_vec3 c_a, ff_real area_a, ff_vec3 c_b, ff_real area_b) {
  ff_real side = sqrt(fmax(area_a, area_b));
  return HR_PLANE_TOLERANCE * side +
         HR_ROUNDING_TOLERANCE * (fmax(length(c_a), length(c_b)) + side);
}

// True when every corner of `a` lies in front of (or on) the plane through `point` with unit
// normal `normal`, up to `tolerance`.
FF_FN int hr_all_in_front(const ff_vec3* a, int a_count, ff_vec3 normal, ff_vec3 point,
                          ff_real tolerance) {
  for (int k = 0; k < a_count; ++k) {
    if (dot(normal, a[k] - point) < -tolerance) return 0;
  }
  return 1;
}

// F from receiver node to sender node, without occlusion. The formula of `kind` at the
// receiver's samples (ff_element_to_element) when each node lies wholly in front of the other.
// When one straddles the other's plane, a one-point estimate is blind to the part it cannot
// see (a receiver centroid behind the sender's plane gives 0 for a pair that exchanges light),
// so the larger of two one-point estimates is taken: at the receiver, and at the sender turned
// around by reciprocity (A_r F_rs = A_s F_sr). 0 for pairs that cannot exchange light at all.
FF_FN ff_real hr_link_form_factor(const ff_vec3* r_corners, int r_count, ff_vec3 r_normal,
                                  ff_vec3 r_centroid, ff_real r_area, const ff_vec3* s_corners,
                                  int s_count, ff_vec3 s_normal, ff_vec3 s_centroid, ff_real s_area,
                                  int kind, int samples) {
  ff_real direct = ff_element_to_element(r_corners, r_count, r_normal, r_centroid, s_corners,
                                         s_count, s_normal, s_centroid, s_area, kind, samples);
  ff_real tolerance = hr_plane_tolerance(r_centroid, r_area, s_centroid, s_area);
  if (hr_all_in_front(s_corners, s_count, r_normal, r_centroid, tolerance) &&
      hr_all_in_front(r_corners, r_count, s_normal, s_centroid, tolerance)) {
    return direct;
  }
  ff_real reverse = ff_element_to_element(s_corners, s_count, s_normal, s_centroid, r_corners,
                                          r_count, r_normal, r_centroid, r_area, kind, samples);
  return ff_clamp_unit(fmax(direct, reverse * s_area / r_area));
}

// Links made at an ancestor carry the ancestor's view of their senders, so the unoccluded form
// factors a leaf receives through do not add up to what the leaf itself sees: in a closed room
// about 1.002 instead of 1 over the scene, which a bright room multiplies by 1 / (1 - rho)
// (+29% at rho 0.99), and near an edge or a corner far more (a floor leaf in a corner of the
// Cornell box: 0.96 where it sees 0.78, most of it from one coarse link to the wall beside it).
// A leaf's own links are evaluated at the leaf itself (the emitter rule of hr_refine brings
// direct light down to them), so the gathered radiosity it inherits from its ancestors is scaled
// by what its scene form factor (the exact, analytic F from its own samples to every root
// polygon, unoccluded) leaves after its own links, over those inherited links' F: its links
// then add up to the scene it sees, occlusion as their rays found it. The scale is at most
// HR_MAX_NORMALIZATION, so that a few remaining coarse links are not made to carry all that the
// rest miss, and at least 0: where the leaf's own links already see nearly all of its scene, its
// ancestors' links claim what it does not see (a slab room's ceiling leaf near a wall inherits
// 0.088 of F where 0.026 is left, and a floor of 1/2 kept the room 2.6% too bright); 1 where
// nothing is inherited (hr_own_normalization scales such a leaf's own links instead).
#define HR_MAX_NORMALIZATION ((ff_real)2)

// want / have within [1 / HR_MAX_NORMALIZATION, HR_MAX_NORMALIZATION]; 1 for nothing to scale.
FF_FN ff_real hr_clamped_scale(ff_real want, ff_real have) {
  if (!(have > (ff_real)0)) return (ff_real)1;
  return fmin(fmax(want / have, (ff_real)1 / HR_MAX_NORMALIZATION), HR_MAX_NORMALIZATION);
}

FF_FN ff_real hr_link_normalization(ff_real scene_form_factor, ff_real own_form_factor,
                                    ff_real inherited_form_factor) {
  if (!(inherited_form_factor > (ff_real)0)) return (ff_real)1;
  return fmin(fmax((scene_form_factor - own_form_factor) / inherited_form_factor, (ff_real)0),
              HR_MAX_NORMALIZATION);
}

// A leaf that inherits nothing (every link of its ancestors was pushed down to it) has only its
// own links, whose F, seen through their senders' column scales t, need not add up to its scene
// either: scaled here by the same clamped ratio, so that every row adds up. Left at 1, such
// leaves kept the closed cube at rho 0.999 2e-5 a bounce too bright (+1.7% to +3.7%, by eps).
// 1 for a leaf that inherits.
FF_FN ff_real hr_own_normalization(ff_real scene_form_factor, ff_real own_form_factor,
                                   ff_real inherited_form_factor) {
  if (inherited_form_factor > (ff_real)0) return (ff_real)1;
  return hr_clamped_scale(scene_form_factor, own_form_factor);
}

// The rows above make what each leaf receives add up; what each leaf sends must add up too, or
// energy is made or lost where it goes (a closed cube at rho 0.99 kept +0.8% from that, a lamp
// of 1e-4 of a room's area -0.9%). A leaf's light reaches the scene through every link whose
// sender is the leaf or an ancestor of it: its column sum is those links' unoccluded F weighted
// by their receivers' areas (times the receivers' row scales) over the senders' areas. By
// reciprocity it is the leaf's own scene form factor, so the radiosity a leaf sends is scaled
// by their ratio, within [1 / HR_MAX_NORMALIZATION, HR_MAX_NORMALIZATION] (not down to 0 as a
// row: a leaf that sent nothing would be a sink); 1 where nothing is linked. Rows and
// columns are balanced in turn, once an iteration, as Sinkhorn's balancing of a matrix does.
FF_FN ff_real hr_column_normalization(ff_real scene_form_factor, ff_real column_sum) {
  return hr_clamped_scale(scene_form_factor, column_sum);
}

// The column scale an iteration takes: half the way (in ratio) from the last one to the one the
// columns ask for. The columns are summed with the row scales of the iteration before, so
// whole steps swing between two states instead of settling (the closed cube never converged).
FF_FN ff_real hr_column_step(ff_real previous, ff_real wanted) { return sqrt(previous * wanted); }

// Whether a visibility ray from x_a on node a to x_b on node b counts: each end lies in front of
// (or on) the other node's plane. F already leaves out what lies behind a plane (the
// horizon-clipped formula), so the rays estimate only how much of what faces is unblocked;
// counting rays to the back of a straddling node, which the node's own solid blocks, would take
// the horizon off twice.
FF_FN int hr_ray_counts(ff_vec3 x_a, ff_vec3 n_a, ff_vec3 c_a, ff_vec3 x_b, ff_vec3 n_b,
                        ff_vec3 c_b, ff_real tolerance) {
  return dot(n_b, x_a - c_b) >= -tolerance && dot(n_a, x_b - c_a) >= -tolerance;
}

// Whether a leaf may be split: above the depth limit, and its children (a quarter of its area
// on average) not below the smallest area allowed.
FF_FN int hr_may_split(int level, ff_real area, int max_depth, ff_real min_area) {
  return level < max_depth && area * (ff_real)0.25 >= min_area;
}

// Whether hr_refine splits the link whatever its visibility: its unoccluded power is above both
// thresholds and one of its nodes may be split. Such a link needs no rays: it is replaced by
// its children in the next round.
FF_FN int hr_refined_whatever_visibility(ff_real sender_radiosity, ff_real form_factor,
                                         ff_real receiver_area, int receiver_splittable,
                                         int sender_splittable, ff_real eps, ff_real shadow_eps) {
  ff_real power = sender_radiosity * form_factor * receiver_area;
  return power > fmax(eps, shadow_eps) && (receiver_splittable || sender_splittable);
}

// Whether a link is faint: the power it carries, B_s F A_r, is at most HR_FAINT_LINK_FRACTION of
// eps and at most shadow_eps, so the oracle keeps it whatever its visibility; and the radiosity
// it brings, B_s F, is at most HR_FAINT_LINK_FRACTION of the scene's mean radiosity, so an error
// in its V moves the receiver's B by about that at most (times the rows' and columns' scales).
// (Power alone is not enough: a small receiver takes much of its B through links of little
// power.) A clustered solve's visibility of a faint link takes fewer rays
// (HierarchicalSettings::faint_rays), cast again with all of them once the link is no longer
// faint. Before the first refinement (thresholds 0), a link from a sender that does not emit is
// faint.
#define HR_FAINT_LINK_FRACTION ((ff_real)1 / 64)

FF_FN int hr_faint_link(ff_real sender_radiosity, ff_real form_factor, ff_real receiver_area,
                        ff_real eps, ff_real shadow_eps, ff_real mean_radiosity) {
  ff_real brought = sender_radiosity * form_factor;
  return brought * receiver_area <= fmin(HR_FAINT_LINK_FRACTION * eps, shadow_eps) &&
         brought <= HR_FAINT_LINK_FRACTION * mean_radiosity;
}

// Decisions of the refinement oracle.
#define HR_KEEP 0
#define HR_SPLIT_RECEIVER 1
#define HR_SPLIT_SENDER 2

// The BF oracle (HSA91; thesis Alg. 6 and 7): a link carries B_s F A_r of power before
// occlusion (B_s the sender's radiosity summed over channels, F the link's unoccluded form
// factor). It is refined when that exceeds `eps`, or `shadow_eps` (smaller) when it is partly
// occluded: the rays then say how much arrives but not where, and only smaller nodes resolve the
// shadow edge. The larger node is split (HSA91: the one that subtends the larger solid angle
// seen from the other), except that a link from an emitter that the receiver sees small (F below
// HR_EMITTER_RULE_FORM_FACTOR) splits its receiver (the thesis's oracle shader, 10.2.3): an
// emitter's B is nearly uniform and the analytic form factor takes the whole emitter exactly
// from any receiver point, so only the receiver's side varies. Where the emitter fills much of
// the receiver's view, what lies between them hides different parts of it from different
// receiver points, so the emitter is split like any sender: a floor emitting under a shelf kept
// whole lost 0.7% of its light to the shelf's shadow (the box 1.2% too dark). The other node is
// split when the chosen one may not be; *_splittable are 1 for a node that has children or may
// get them (hr_may_split).
#define HR_EMITTER_RULE_FORM_FACTOR ((ff_real)0.025)

FF_FN int hr_refine(ff_real sender_radiosity, int sender_emits, ff_real form_factor,
                    ff_real visibility, ff_real receiver_area, ff_real sender_area,
                    int receiver_splittable, int sender_splittable, ff_real eps,
                    ff_real shadow_eps) {
  ff_real power = sender_radiosity * form_factor * receiver_area;
  // A link whose rays are all blocked carries no light, but its F counts in the leaves'
  // hr_link_normalization for the part of the scene they do not see: kept coarse, taken at a
  // large receiver's centroid, it misstates that part for leaves away from it, and the scale
  // then misweighs everything else they inherit (the Cornell box's leaves behind and beside the
  // blocks; a floor under a shelf lost 0.7% of what it sees). So it is refined like a visible
  // link, above eps and by the same rule: a ray that grazes an edge and turns V from 0 to 1/16
  // then changes nothing above eps.
  const int partly_visible = visibility > (ff_real)0 && visibility < (ff_real)1;
  if (power <= (partly_visible ? shadow_eps : eps)) return HR_KEEP;
  if ((sender_emits && form_factor < HR_EMITTER_RULE_FORM_FACTOR) || receiver_area >= sender_area) {
    if (receiver_splittable) return HR_SPLIT_RECEIVER;
    if (sender_splittable) return HR_SPLIT_SENDER;
  } else {
    if (sender_splittable) return HR_SPLIT_SENDER;
    if (receiver_splittable) return HR_SPLIT_RECEIVER;
  }
  return HR_KEEP;
}

// The scene's radiated power (sum A B) as the oracle's thresholds scale with it: rounded to 8
// significant bits (within 0.4%), which the thresholds do not need, so that the CPU's double sum
// and the device's float sum round to the same value (unless they straddle a rounding boundary,
// about one case in 10^4) and both backends refine alike.
FF_FN ff_real hr_threshold_power(ff_real radiated_power) {
  int exponent;
  ff_real mantissa = frexp(radiated_power, &exponent);
  return ldexp(round(mantissa * (ff_real)256) / (ff_real)256, exponent);
}

#ifndef __OPENCL_VERSION__
}  // namespace radiosity
#endif

#endif  // RADIOSITY_HIERARCHICAL_LINK_H
