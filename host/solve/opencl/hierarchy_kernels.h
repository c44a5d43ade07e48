// The kernels of hierarchical radiosity on the device (kernels/hierarchy_*.cl), each bound by the
// names of its argument list (shared/hierarchy_kernel_args.h), built once per runtime.
#pragma once

#include <string>

#include "cl/runtime.h"
#include "shared/hierarchy_kernel_args.h"
#include "solve/opencl/kernel_binding.h"

namespace radiosity {

KERNEL_SIGNATURE(DecideLinks, decide_links, DECIDE_LINKS_ARGS);
KERNEL_SIGNATURE(CopyRoundCounts, copy_round_counts, COPY_ROUND_COUNTS_ARGS);
KERNEL_SIGNATURE(SplitNodes, split_nodes, SPLIT_NODES_ARGS);
KERNEL_SIGNATURE(UndoSplits, undo_splits, UNDO_SPLITS_ARGS);
KERNEL_SIGNATURE(MakeRootPairs, make_root_pairs, MAKE_ROOT_PAIRS_ARGS);
KERNEL_SIGNATURE(FlagSurviving, flag_surviving, FLAG_SURVIVING_ARGS);
KERNEL_SIGNATURE(CompactRootLinks, compact_root_links, COMPACT_ROOT_LINKS_ARGS);
KERNEL_SIGNATURE(PlaceRootSegments, place_root_segments, PLACE_ROOT_SEGMENTS_ARGS);
KERNEL_SIGNATURE(CandidateFormFactors, candidate_form_factors, CANDIDATE_FORM_FACTORS_ARGS);
KERNEL_SIGNATURE(CandidateVisibility, candidate_visibility, CANDIDATE_VISIBILITY_ARGS);
KERNEL_SIGNATURE(ReplaceLinks, replace_links, REPLACE_LINKS_ARGS);
KERNEL_SIGNATURE(ScanMergedSizes, scan_merged_sizes, SCAN_MERGED_SIZES_ARGS);
KERNEL_SIGNATURE(ScatterMerged, scatter_merged, SCATTER_MERGED_ARGS);
KERNEL_SIGNATURE(OrderArrivals, order_arrivals, ORDER_ARRIVALS_ARGS);
KERNEL_SIGNATURE(GatherLinks, gather_links, GATHER_LINKS_ARGS);
KERNEL_SIGNATURE(SumColumns, sum_columns, SUM_COLUMNS_ARGS);
KERNEL_SIGNATURE(PullLeaves, pull_leaves, PULL_LEAVES_ARGS);
KERNEL_SIGNATURE(PullLevel, pull_level, PULL_LEVEL_ARGS);
KERNEL_SIGNATURE(PullTopLevels, pull_top_levels, PULL_TOP_LEVELS_ARGS);
KERNEL_SIGNATURE(AddAmbient, add_ambient, ADD_AMBIENT_ARGS);
KERNEL_SIGNATURE(SumRadiatedPower, sum_radiated_power, SUM_RADIATED_POWER_ARGS);
KERNEL_SIGNATURE(InheritMaterials, inherit_materials, INHERIT_MATERIALS_ARGS);

struct HierarchyKernels {
  // Builds the four programs with `options` (the round counts' layout besides group_options).
  HierarchyKernels(ClRuntime& runtime, const std::string& options);

  // Every kernel lets the buffers it keeps go (before retired buffers are released).
  void forget_arguments();

  // hierarchy_refine.cl
  BoundKernel<DecideLinks> decide_links;
  BoundKernel<CopyRoundCounts> copy_round_counts;
  BoundKernel<SplitNodes> split_nodes;
  BoundKernel<UndoSplits> undo_splits;
  BoundKernel<MakeRootPairs> make_root_pairs;
  BoundKernel<FlagSurviving> flag_surviving;
  BoundKernel<CompactRootLinks> compact_root_links;
  BoundKernel<PlaceRootSegments> place_root_segments;
  // hierarchy_links.cl
  BoundKernel<CandidateFormFactors> candidate_form_factors;
  BoundKernel<CandidateVisibility> candidate_visibility;
  BoundKernel<ReplaceLinks> replace_links;
  // hierarchy_merge.cl
  BoundKernel<ScanMergedSizes> scan_merged_sizes;
  BoundKernel<ScatterMerged> scatter_merged;
  BoundKernel<OrderArrivals> order_arrivals;
  // hierarchy_solve.cl
  BoundKernel<GatherLinks> gather_links;
  BoundKernel<SumColumns> sum_columns;
  BoundKernel<PullLeaves> pull_leaves;
  BoundKernel<PullLevel> pull_level;
  BoundKernel<PullTopLevels> pull_top_levels;
  BoundKernel<AddAmbient> add_ambient;
  BoundKernel<SumRadiatedPower> sum_radiated_power;
  BoundKernel<InheritMaterials> inherit_materials;
};

}  // namespace radiosity
