// The host's side of every kernel whose arguments it binds by name (kernel_binding.h): one
// KERNEL_SIGNATURE per kernel from its argument list, those of the hierarchy
// (shared/hierarchy_kernel_args.h, kernels/hierarchy_*.cl) and of the uniform mesh's solvers
// (shared/uniform_kernel_args.h: formfactor_matrix.cl, jacobi.cl, progressive.cl) and of the
// building blocks (shared/primitive_kernel_args.h: scan.cl, reduce.cl, copy.cl).
#pragma once

#include "shared/hierarchy_kernel_args.h"
#include "shared/primitive_kernel_args.h"
#include "shared/uniform_kernel_args.h"
#include "solve/opencl/kernel_binding.h"

namespace radiosity {

// Hierarchical radiosity.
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

// The uniform mesh: the gather matrix, Jacobi sweeps, progressive shots.
KERNEL_SIGNATURE(FormFactorMatrix, formfactor_matrix, FORMFACTOR_MATRIX_ARGS);
KERNEL_SIGNATURE(JacobiSweep, jacobi_sweep, JACOBI_SWEEP_ARGS);
KERNEL_SIGNATURE(JacobiAmbient, jacobi_ambient, JACOBI_AMBIENT_ARGS);
KERNEL_SIGNATURE(SelectInGroups, select_in_groups, SELECT_IN_GROUPS_ARGS);
KERNEL_SIGNATURE(SelectShooter, select_shooter, SELECT_SHOOTER_ARGS);
KERNEL_SIGNATURE(Shoot, shoot, SHOOT_ARGS);
KERNEL_SIGNATURE(UnshotPower, unshot_power, UNSHOT_POWER_ARGS);

// The building blocks: prefix sums, sums, and the copies the benchmarks time.
KERNEL_SIGNATURE(ScanBlocks, scan_blocks, SCAN_BLOCKS_ARGS);
KERNEL_SIGNATURE(AddBlockOffsets, add_block_offsets, ADD_BLOCK_OFFSETS_ARGS);
KERNEL_SIGNATURE(AddBlockPrefix, add_block_prefix, ADD_BLOCK_PREFIX_ARGS);
KERNEL_SIGNATURE(ReduceSum, reduce_sum, REDUCE_SUM_ARGS);
KERNEL_SIGNATURE(ReduceSum4, reduce_sum4, REDUCE_SUM4_ARGS);
KERNEL_SIGNATURE(CopyFloat4, copy_float4, COPY_FLOAT4_ARGS);
KERNEL_SIGNATURE(CopyFloat4BesideBuffers, copy_float4_beside_buffers,
                 COPY_FLOAT4_BESIDE_BUFFERS_ARGS);
KERNEL_SIGNATURE(CopyFloat4IntoBuffers, copy_float4_into_buffers, COPY_FLOAT4_INTO_BUFFERS_ARGS);

}  // namespace radiosity
