// HierarchyKernels: the hierarchical program built, its kernels bound by name.
#include "solve/opencl/hierarchy_kernels.h"

#include "cl/kernel_source.h"

namespace radiosity {

HierarchyKernels::HierarchyKernels(ClRuntime& runtime, const std::string& options) {
  const cl::Program program =
      runtime.build("hierarchy", program_source("hierarchy.cl"), options);
  decide_links = BoundKernel<DecideLinks>(program);
  copy_round_counts = BoundKernel<CopyRoundCounts>(program);
  split_nodes = BoundKernel<SplitNodes>(program);
  undo_splits = BoundKernel<UndoSplits>(program);
  make_root_pairs = BoundKernel<MakeRootPairs>(program);
  flag_surviving = BoundKernel<FlagSurviving>(program);
  compact_root_links = BoundKernel<CompactRootLinks>(program);
  place_root_segments = BoundKernel<PlaceRootSegments>(program);
  candidate_form_factors = BoundKernel<CandidateFormFactors>(program);
  candidate_visibility = BoundKernel<CandidateVisibility>(program);
  replace_links = BoundKernel<ReplaceLinks>(program);
  scan_merged_sizes = BoundKernel<ScanMergedSizes>(program);
  scatter_merged = BoundKernel<ScatterMerged>(program);
  order_arrivals = BoundKernel<OrderArrivals>(program);
  gather_links = BoundKernel<GatherLinks>(program);
  sum_columns = BoundKernel<SumColumns>(program);
  pull_leaves = BoundKernel<PullLeaves>(program);
  pull_level = BoundKernel<PullLevel>(program);
  pull_top_levels = BoundKernel<PullTopLevels>(program);
  add_ambient = BoundKernel<AddAmbient>(program);
  sum_radiated_power = BoundKernel<SumRadiatedPower>(program);
  inherit_materials = BoundKernel<InheritMaterials>(program);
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
