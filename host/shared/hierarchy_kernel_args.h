// The argument lists of the hierarchical radiosity kernels (kernels/hierarchy_*.cl), in the form
// of shared/kernel_args.h: each kernel's signature is PARAMS_OF its list, and the host binds
// its arguments by these names (host/solve/opencl/kernel_signatures.h). The kernels' comments
// say what each argument holds.
#ifndef RADIOSITY_HIERARCHY_KERNEL_ARGS_H
#define RADIOSITY_HIERARCHY_KERNEL_ARGS_H

#include "shared/kernel_args.h"

// What the oracle reads of the nodes besides their areas (which the kernels take with the node
// geometry), its thresholds (eps and shadow_eps fractions of the scene's radiated power, which
// sum_radiated_power keeps), and where it leaves the leaves to split (flags, and their count
// per SPLIT_BLOCK nodes) and the counters of the round it decides (`counters`: the first of the
// pair in round_counts).
#define ORACLE_ARGS(V, R, W)                                                                     \
  R(float4, radiosity), R(float4, emission), R(int, levels), R(int, first_child), V(float, eps), \
      V(float, shadow_eps), R(float, radiated_power), V(float, min_area), V(int, max_depth),     \
      W(uint, split_wanted), W(uint, split_counts), W(uint, round_counts), V(int, counters)

// The node arrays a round reads and split_nodes extends.
#define NODE_ARGS(V, R, W)                                                                    \
  W(float4, corners), W(int, corner_counts), W(float4, normals), W(float4, centroids),        \
      W(float, areas), W(int, surfaces), W(float4, reflectance), W(float4, emission),         \
      W(float4, radiosity), W(float4, gathered), W(int, parents), W(int, first_child),        \
      W(int, levels), W(float, scene_form_factors), W(float4, ambient_gains), W(float4, sent), \
      W(float4, sent_gains), W(uint, column_sums)

// The arrays that pull carries up, besides B.
#define PULLED_ARGS(V, R, W) W(float4, ambient_gains), W(float4, sent), W(float4, sent_gains)

// hierarchy_refine.cl
#define DECIDE_LINKS_ARGS(V, R, W)                                                        \
  V(int, link_count), R(int, receivers), R(int, senders), R(float, form_factors),         \
      R(float, visibilities), R(float, areas), ORACLE_ARGS(V, R, W), W(uchar, decisions), \
      W(int, refined_links), W(uint, kept_scan), W(uint, kept_totals)
#define COPY_ROUND_COUNTS_ARGS(V, R, W) V(int, count), R(uint, round_counts), W(uint, counts_read)
#define SPLIT_NODES_ARGS(V, R, W)                                                            \
  V(int, node_count), V(int, node_room), V(int, counters), V(int, root_count),               \
      V(int, receiver_samples), W(uint, split_wanted), R(uint, split_counts),                \
      V(int, offsets_given), R(uint, split_offsets), NODE_ARGS(V, R, W), W(int, link_begin), \
      W(int, link_count_of), W(uint, arrivals), W(uint, round_counts)
#define MAKE_ROOT_PAIRS_ARGS(V, R, W)                                 \
  V(int, first_receiver), V(int, receiver_count), V(int, root_count), \
      W(int, candidate_receivers), W(int, candidate_senders)
#define FLAG_SURVIVING_ARGS(V, R, W) \
  V(int, count), R(float, candidate_form_factors), W(uint, flags)
#define COMPACT_ROOT_LINKS_ARGS(V, R, W)                                                    \
  V(int, count), V(int, link_base), R(int, candidate_receivers), R(int, candidate_senders), \
      R(float, candidate_form_factors), R(float, candidate_visibilities), R(uint, slots),   \
      W(int, link_receivers), W(int, link_senders), W(float, link_form_factors),            \
      W(float, link_visibilities)
#define PLACE_ROOT_SEGMENTS_ARGS(V, R, W)                                                \
  V(int, first_receiver), V(int, receiver_count), V(int, root_count), V(int, link_base), \
      R(uint, slots), W(int, link_begin), W(int, link_count_of)
#define UNDO_SPLITS_ARGS(V, R, W) V(int, node_count), W(int, first_child)

// hierarchy_links.cl
#define CANDIDATE_FORM_FACTORS_ARGS(V, R, W)                                    \
  V(int, count), R(int, candidate_receivers), R(int, candidate_senders),        \
      FORM_FACTOR_SETTING_ARGS(V, R, W), MESH_ARGS(V, R, W), BVH_ARGS(V, R, W), \
      W(float, form_factors), W(float, visibilities)
#define CANDIDATE_VISIBILITY_ARGS(V, R, W)                                             \
  V(int, count), R(int, candidate_receivers), R(int, candidate_senders), V(int, rays), \
      MESH_ARGS(V, R, W), BVH_ARGS(V, R, W), W(float, visibilities)
#define REPLACE_LINKS_ARGS(V, R, W)                                                            \
  V(int, bound), V(int, per_group), V(int, refined_at), V(int, node_count), V(int, node_room), \
      V(int, spent_counters), W(uint, spent_split_counts), R(int, receivers), R(int, senders), \
      R(uchar, refined_decisions), R(int, refined_slots), W(int, candidate_receivers),         \
      W(int, candidate_senders), FORM_FACTOR_SETTING_ARGS(V, R, W), MESH_ARGS(V, R, W),        \
      BVH_ARGS(V, R, W), ORACLE_ARGS(V, R, W), W(uchar, decisions), W(int, refined_links),     \
      W(int, added_receivers), W(int, added_senders), W(float, added_form_factors),            \
      W(float, added_visibilities), W(uint, arrivals), W(uint, arrival_numbers)

// hierarchy_merge.cl
#define SCAN_MERGED_SIZES_ARGS(V, R, W)                                                   \
  V(uint, node_count), R(int, link_begin), R(int, link_count_of), R(uint, kept_scan),     \
      R(uint, kept_totals), W(uint, arrivals), W(int, next_count), W(uint, segment_scan), \
      W(uint, block_totals)
#define SCATTER_MERGED_ARGS(V, R, W)                                                             \
  V(int, link_count), R(int, link_receivers), R(int, link_senders), R(float, link_form_factors), \
      R(float, link_visibilities), R(uchar, link_decisions), R(uint, kept_scan),                 \
      R(uint, kept_totals), R(int, link_begin), R(int, link_count_of), R(uint, segment_scan),    \
      R(uint, segment_totals), V(int, segment_blocks), V(int, node_count), W(int, next_begin),   \
      W(int, next_receivers), W(int, next_senders), W(float, next_form_factors),                 \
      W(float, next_visibilities), V(int, added_count), R(int, added_receivers),                 \
      R(uint, arrival_numbers), W(int, merge_order), W(uint, round_counts)
#define ORDER_ARRIVALS_ARGS(V, R, W)                                                         \
  V(int, added_count), R(int, added_receivers), R(int, added_senders),                       \
      R(float, added_form_factors), R(float, added_visibilities), R(int, link_begin),        \
      R(int, link_count_of), R(uint, kept_scan), R(uint, kept_totals), R(int, next_begin),   \
      R(int, next_count), R(int, merge_order), W(int, next_receivers), W(int, next_senders), \
      W(float, next_form_factors), W(float, next_visibilities)

// hierarchy_solve.cl
#define GATHER_LINKS_ARGS(V, R, W)                                                             \
  V(int, node_count), R(int, link_begin), R(int, link_count_of), R(int, senders),              \
      R(float, form_factors), R(float, visibilities), R(float4, sent), R(float4, reflectance), \
      W(float4, gathered), W(float2, linked_form_factors)
#define SUM_COLUMNS_ARGS(V, R, W)                                                  \
  V(int, link_count), R(int, receivers), R(int, senders), R(float, form_factors),  \
      R(float, areas), R(int, first_child), R(float4, ambient_gains),              \
      R(float4, sent_gains), W(uint, column_sums)
// change_sums: 8 floats per work-group (SUM_* of hierarchy_solve.cl).
#define PULL_LEAVES_ARGS(V, R, W)                                                            \
  V(int, node_count), R(int, parents), R(int, first_child), R(float, areas),                 \
      R(float4, emission), R(float4, reflectance), R(float4, gathered),                      \
      R(float2, linked_form_factors), R(float, scene_form_factors), V(int, balance_columns), \
      R(uint, column_sums), W(float4, radiosity), W(float4, ambient_gains), W(float4, sent), \
      W(float4, sent_gains), W(float, change_sums), V(int, list_levels), R(int, levels),     \
      R(uint, round_counts), W(uint, level_fill), W(int, level_nodes)
#define PULL_LEVEL_ARGS(V, R, W)                                                              \
  V(int, first), V(int, count), V(int, two_levels), R(int, level_nodes), R(int, first_child), \
      R(float, areas), W(float4, radiosity), PULLED_ARGS(V, R, W)
#define PULL_TOP_LEVELS_ARGS(V, R, W)                                            \
  V(int, top_levels), R(int, level_nodes), R(int, first_child), R(float, areas), \
      W(float4, radiosity), PULLED_ARGS(V, R, W), V(int, change_groups),         \
      R(float, change_sums), W(uint, round_counts), W(uint, level_fill), W(float4, ambient)
#define ADD_AMBIENT_ARGS(V, R, W)                                                          \
  V(int, node_count), R(float4, ambient), R(float4, ambient_gains), R(float4, sent_gains), \
      W(float4, radiosity), W(float4, sent), W(uint, column_sums)
#define SUM_RADIATED_POWER_ARGS(V, R, W) \
  V(int, root_count), R(float, areas), R(float4, radiosity), W(float, radiated_power)
#define INHERIT_MATERIALS_ARGS(V, R, W)                                             \
  V(int, root_count), V(int, node_count), R(int, parents), W(float4, reflectance), \
      W(float4, emission)

#endif  // RADIOSITY_HIERARCHY_KERNEL_ARGS_H
