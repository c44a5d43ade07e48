// The near field of the full-matrix methods: element pairs large against their distance.
//
// In the common subset of C++ and OpenCL C, after formfactor.h (ff_real, ff_vec3, FF_FN and
// the point formulas). A receiver-centroid estimate (ff_element_to_element) is blind to how a
// near sender's view changes across the receiver: in a closed 1000 x 1 x 1 corridor the 2 x 1
// wall elements beside the lit end cap took, at their centres, 63% of the light that leaves the
// cap (-28% of the corridor's power). Its rows are right, though: from any point a closed
// room's senders cover the hemisphere, so a row sums to 1 exactly. Near pairs here take one
// quadrature of the double area integral A_r F_rs = A_s F_sr for both directions (reciprocal),
// over the smaller element by Gauss-Legendre points with the point formula at each (exact
// inner integral for the analytic kind), and each receiver's near entries are scaled to the sum
// its centroid estimate gives them (ff_near_field_scale), so rows keep their sum and a bright
// closed room its stability. Far pairs keep the centroid estimate.
#ifndef RADIOSITY_PAIR_FORMFACTOR_H
#define RADIOSITY_PAIR_FORMFACTOR_H

#include "shared/formfactor.h"

#ifndef __OPENCL_VERSION__
namespace radiosity {
using std::ceil;
#define FF_CONSTANT static const
#else
#define FF_CONSTANT __constant
#endif

// Near pairs (ff_near_pair): their gap below this many times the larger element's size.
#define FF_NEAR_GAP_PER_SIZE ((ff_real)2)
// Points per side of the quadrature, at most (a touching pair takes this many).
#define FF_MAX_QUADRATURE_ORDER 8
// A near pair whose gap is g, integrated over an element of size (circumradius) h, takes
// ceil(FF_QUADRATURE_ORDER_PER_SIZE h / g) points per side, at most FF_MAX_QUADRATURE_ORDER.
#define FF_QUADRATURE_ORDER_PER_SIZE ((ff_real)2)

// Gauss-Legendre rules on [0, 1] of orders 1 to FF_MAX_QUADRATURE_ORDER, each point a node and
// its weight, the rule of order n from point n (n - 1) / 2 on (Abramowitz and Stegun 25.4.29,
// mapped from [-1, 1]).
#define FF_GAUSS_TABLE_SIZE (FF_MAX_QUADRATURE_ORDER * (FF_MAX_QUADRATURE_ORDER + 1) / 2)
// clang-format off
FF_CONSTANT ff_real ff_gauss_points[2 * FF_GAUSS_TABLE_SIZE] = {
    // order 1
    (ff_real)0.5, (ff_real)1,
    // order 2
    (ff_real)0.21132486540518711, (ff_real)0.5,
    (ff_real)0.78867513459481287, (ff_real)0.5,
    // order 3
    (ff_real)0.11270166537925831, (ff_real)0.27777777777777779,
    (ff_real)0.5, (ff_real)0.44444444444444442,
    (ff_real)0.8872983346207417, (ff_real)0.27777777777777779,
    // order 4
    (ff_real)0.069431844202973714, (ff_real)0.17392742256872692,
    (ff_real)0.33000947820757187, (ff_real)0.32607257743127305,
    (ff_real)0.66999052179242813, (ff_real)0.32607257743127305,
    (ff_real)0.93056815579702634, (ff_real)0.17392742256872692,
    // order 5
    (ff_real)0.046910077030668004, (ff_real)0.11846344252809454,
    (ff_real)0.23076534494715845, (ff_real)0.23931433524968324,
    (ff_real)0.5, (ff_real)0.28444444444444444,
    (ff_real)0.7692346550528415, (ff_real)0.23931433524968324,
    (ff_real)0.95308992296933204, (ff_real)0.11846344252809454,
    // order 6
    (ff_real)0.033765242898423989, (ff_real)0.085662246189585178,
    (ff_real)0.16939530676686773, (ff_real)0.1803807865240693,
    (ff_real)0.38069040695840156, (ff_real)0.23395696728634552,
    (ff_real)0.61930959304159849, (ff_real)0.23395696728634552,
    (ff_real)0.83060469323313224, (ff_real)0.1803807865240693,
    (ff_real)0.96623475710157603, (ff_real)0.085662246189585178,
    // order 7
    (ff_real)0.025446043828620736, (ff_real)0.064742483084434851,
    (ff_real)0.12923440720030277, (ff_real)0.13985269574463832,
    (ff_real)0.29707742431130141, (ff_real)0.19091502525255946,
    (ff_real)0.5, (ff_real)0.2089795918367347,
    (ff_real)0.70292257568869854, (ff_real)0.19091502525255946,
    (ff_real)0.87076559279969723, (ff_real)0.13985269574463832,
    (ff_real)0.9745539561713793, (ff_real)0.064742483084434851,
    // order 8
    (ff_real)0.019855071751231884, (ff_real)0.050614268145188129,
    (ff_real)0.10166676129318664, (ff_real)0.11119051722668724,
    (ff_real)0.2372337950418355, (ff_real)0.15685332293894363,
    (ff_real)0.40828267875217511, (ff_real)0.181341891689181,
    (ff_real)0.59171732124782495, (ff_real)0.181341891689181,
    (ff_real)0.7627662049581645, (ff_real)0.15685332293894363,
    (ff_real)0.89833323870681336, (ff_real)0.11119051722668724,
    (ff_real)0.98014492824876809, (ff_real)0.050614268145188129};
// clang-format on

// The largest distance of a corner from the centroid.
FF_FN ff_real ff_element_size(const ff_vec3* corners, int corner_count, ff_vec3 centroid) {
  ff_real size = (ff_real)0;
  for (int k = 0; k < corner_count; ++k) size = fmax(size, length(corners[k] - centroid));
  return size;
}

// Points per side for a pair integrated over an element of size `size`: the gap between the
// elements' bounding spheres against that size (touching or overlapping spheres take the most),
// and never fewer than min_order.
FF_FN int ff_quadrature_order(ff_real size, ff_real other_size, ff_real centroid_distance,
                              int min_order) {
  ff_real gap = centroid_distance - size - other_size;
  int order = FF_MAX_QUADRATURE_ORDER;
  if (gap > FF_QUADRATURE_ORDER_PER_SIZE * size / (ff_real)FF_MAX_QUADRATURE_ORDER) {
    order = (int)ceil(FF_QUADRATURE_ORDER_PER_SIZE * size / gap);
  }
  if (order < min_order) order = min_order;
  return order < FF_MAX_QUADRATURE_ORDER ? order : FF_MAX_QUADRATURE_ORDER;
}

// Point (i, j) of the order-n product rule on a triangle or quad element, and its weight, in
// proportion to the area it stands for: the bilinear map of a quad with its Jacobian, and a
// triangle as a square collapsed onto corner 0 (x = c0 + u (c1 - c0) + u v (c2 - c1), Jacobian
// in proportion to u; Stroud's conical product rule), which has no fold for the rule to cross.
FF_FN ff_vec3 ff_quadrature_point(const ff_vec3* corners, int corner_count, int n, int i, int j,
                                  ff_real* weight) {
  int first = n * (n - 1) / 2;
  ff_real u = ff_gauss_points[2 * (first + i)];
  ff_real v = ff_gauss_points[2 * (first + j)];
  ff_real w = ff_gauss_points[2 * (first + i) + 1] * ff_gauss_points[2 * (first + j) + 1];
  if (corner_count == 4) {
    ff_vec3 along_u = (corners[1] - corners[0]) * (1 - v) + (corners[2] - corners[3]) * v;
    ff_vec3 along_v = (corners[3] - corners[0]) * (1 - u) + (corners[2] - corners[1]) * u;
    *weight = w * length(cross(along_u, along_v));
    return ff_point_on(corners, 4, u, v);
  }
  *weight = w * u;
  return corners[0] + (corners[1] - corners[0]) * u + (corners[2] - corners[1]) * (u * v);
}

// F from the receiver to the sender, averaged over the receiver by the pair's quadrature (order
// 1: ff_element_to_element at the centroid). 0 for elements that cannot see each other.
FF_FN ff_real ff_pair_quadrature(const ff_vec3* receiver_corners, int receiver_count,
                                 ff_vec3 receiver_normal, ff_vec3 receiver_centroid,
                                 const ff_vec3* sender_corners, int sender_count,
                                 ff_vec3 sender_normal, ff_vec3 sender_centroid,
                                 ff_real sender_area, int kind, int min_order) {
  int n = ff_quadrature_order(ff_element_size(receiver_corners, receiver_count, receiver_centroid),
                              ff_element_size(sender_corners, sender_count, sender_centroid),
                              length(sender_centroid - receiver_centroid), min_order);
  if (n <= 1) {
    return ff_element_to_element(receiver_corners, receiver_count, receiver_normal,
                                 receiver_centroid, sender_corners, sender_count, sender_normal,
                                 sender_centroid, sender_area, kind, 1);
  }
  if (!ff_may_face(receiver_corners, receiver_count, receiver_normal, receiver_centroid,
                   sender_corners, sender_count, sender_normal, sender_centroid, sender_area)) {
    return (ff_real)0;
  }
  ff_real sum = (ff_real)0;
  ff_real weights = (ff_real)0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      ff_real weight;
      ff_vec3 x = ff_quadrature_point(receiver_corners, receiver_count, n, i, j, &weight);
      sum += weight * ff_point_to_element(x, receiver_normal, sender_corners, sender_count,
                                          sender_normal, sender_centroid, sender_area, kind);
      weights += weight;
    }
  }
  return sum / weights;
}

// Areas within this fraction of each other count as equal: elements of one uniform grid differ
// by roundings, which the float device and the double CPU must not take for a difference.
#define FF_EQUAL_AREA_FRACTION ((ff_real)1e-5)

// Whether the pair's quadrature runs over element a (else over b): the smaller, the lower
// index where their areas are equal, so that both orders of a pair, and both backends, choose
// alike.
FF_FN int ff_integrates_over_first(ff_real area_a, int index_a, ff_real area_b, int index_b) {
  ff_real margin = FF_EQUAL_AREA_FRACTION * fmax(area_a, area_b);
  if (area_a < area_b - margin) return 1;
  if (area_b < area_a - margin) return 0;
  return index_a < index_b;
}

// F from receiver to sender by the pair's one quadrature: where it runs over the receiver, that
// average; else A_s F_sr / A_r from the one over the sender. Reciprocal: A_r F_rs = A_s F_sr.
FF_FN ff_real ff_reciprocal_form_factor(const ff_vec3* receiver_corners, int receiver_count,
                                        ff_vec3 receiver_normal, ff_vec3 receiver_centroid,
                                        ff_real receiver_area, int receiver_index,
                                        const ff_vec3* sender_corners, int sender_count,
                                        ff_vec3 sender_normal, ff_vec3 sender_centroid,
                                        ff_real sender_area, int sender_index, int kind,
                                        int min_order) {
  if (ff_integrates_over_first(receiver_area, receiver_index, sender_area, sender_index)) {
    return ff_pair_quadrature(receiver_corners, receiver_count, receiver_normal, receiver_centroid,
                              sender_corners, sender_count, sender_normal, sender_centroid,
                              sender_area, kind, min_order);
  }
  return ff_pair_quadrature(sender_corners, sender_count, sender_normal, sender_centroid,
                            receiver_corners, receiver_count, receiver_normal, receiver_centroid,
                            receiver_area, kind, min_order) *
         (sender_area / receiver_area);
}

// Whether a pair is in each other's near field: the gap between their bounding spheres (sizes
// by ff_element_size) below FF_NEAR_GAP_PER_SIZE times the larger size, where a receiver-centroid
// estimate is blind.
FF_FN int ff_near_sizes(ff_real size_a, ff_real size_b, ff_real centroid_distance) {
  return centroid_distance - size_a - size_b < FF_NEAR_GAP_PER_SIZE * fmax(size_a, size_b);
}

FF_FN int ff_near_pair(const ff_vec3* a_corners, int a_count, ff_vec3 a_centroid,
                       const ff_vec3* b_corners, int b_count, ff_vec3 b_centroid) {
  return ff_near_sizes(ff_element_size(a_corners, a_count, a_centroid),
                       ff_element_size(b_corners, b_count, b_centroid),
                       length(b_centroid - a_centroid));
}

// The near-field scale of a receiver: the sum of its near senders' receiver-point factors
// (ff_element_to_element) over the sum of their reciprocal ones. A closed room's row of point
// factors sums to 1 exactly (the senders cover the hemisphere of every point), and the far
// ones are accurate, so their near sum is right although each near entry is not; scaled to
// it, the reciprocal entries keep the row's sum.
FF_FN ff_real ff_near_field_scale(ff_real point_sum, ff_real reciprocal_sum) {
  return reciprocal_sum > (ff_real)0 ? point_sum / reciprocal_sum : (ff_real)1;
}

#ifndef __OPENCL_VERSION__
}  // namespace radiosity
#endif

#endif  // RADIOSITY_PAIR_FORMFACTOR_H
