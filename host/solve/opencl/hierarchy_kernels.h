// The kernels of hierarchical radiosity on the device (kernels/hierarchy_*.cl), each bound by the
// names of its argument list (shared/hierarchy_kernel_args.h), built once per runtime.
#pragma once

#include <string>

#include "cl/runtime.h"
#include "solve/opencl/kernel_signatures.h"

namespace radiosity {

struct HierarchyKernels {
  // Builds the hierarchy program (kernels/hierarchy.cl) with `options` (the round counts' layout
  // besides group_options).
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
