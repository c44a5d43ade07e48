// HierarchyKernels: the hierarchical programs built, their kernels bound by name.
#include "solve/opencl/hierarchy_kernels.h"

#include "cl/kernel_source.h"

namespace radiosity {

HierarchyKernels::HierarchyKernels(ClRuntime& runtime, const std::string& options) {
  const cl::Program refine =
      runtime.build("hierarchy_refine", program_source("hierarchy_refine.cl"), options);
  const cl::Program links =
      runtime.build("hierarchy_links", program_source("hierarchy_links.cl"), options);
  const cl::Program merge =
      runtime.build("hierarchy_merge", program_source("hierarchy_merge.cl"), options);
  const cl::Program solve =
      runtime.build("hierarchy_solve", program_source("hierarchy_solve.cl"), options);
  decide_links = BoundKernel<DecideLinks>(refine);
  copy_round_counts = BoundKernel<CopyRoundCounts>(refine);
  split_nodes = BoundKernel<SplitNodes>(refine);
  undo_splits = BoundKernel<UndoSplits>(refine);
  make_root_pairs = BoundKernel<MakeRootPairs>(refine);
  flag_surviving = BoundKernel<FlagSurviving>(refine);
  compact_root_links = BoundKernel<CompactRootLinks>(refine);
  place_root_segments = BoundKernel<PlaceRootSegments>(refine);
  candidate_form_factors = BoundKernel<CandidateFormFactors>(links);
  candidate_visibility = BoundKernel<CandidateVisibility>(links);
  replace_links = BoundKernel<ReplaceLinks>(links);
  scan_merged_sizes = BoundKernel<ScanMergedSizes>(merge);
  scatter_merged = BoundKernel<ScatterMerged>(merge);
  order_arrivals = BoundKernel<OrderArrivals>(merge);
  gather_links = BoundKernel<GatherLinks>(solve);
  sum_columns = BoundKernel<SumColumns>(solve);
  pull_leaves = BoundKernel<PullLeaves>(solve);
  pull_level = BoundKernel<PullLevel>(solve);
  pull_top_levels = BoundKernel<PullTopLevels>(solve);
  add_ambient = BoundKernel<AddAmbient>(solve);
  sum_radiated_power = BoundKernel<SumRadiatedPower>(solve);
  inherit_materials = BoundKernel<InheritMaterials>(solve);
}

void HierarchyKernels::forget_arguments() {
  const auto forget = [](auto&... kernels) { (kernels.forget(), ...); };
  forget(decide_links, copy_round_counts, split_nodes, undo_splits, make_root_pairs,
         flag_surviving, compact_root_links, place_root_segments, candidate_form_factors,
         candidate_visibility, replace_links, scan_merged_sizes, scatter_merged, order_arrivals,
         gather_links, sum_columns, pull_leaves, pull_level, pull_top_levels, add_ambient,
         sum_radiated_power, inherit_materials);
}

}  // namespace radiosity
