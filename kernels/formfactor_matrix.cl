// The gather matrix K_ij = F_ij V_ij, one work-item per entry, a band of rows per launch.

#include "shared/uniform_kernel_args.h"
#include "common.cl"

#ifndef FORMFACTOR_GROUP_WIDTH
#define FORMFACTOR_GROUP_WIDTH 64
#endif

// Rows are padded to a multiple of 4 floats (row_stride) so sweeps can read them as float4;
// `band` holds rows band_first_row onwards (the matrix may span several buffers). Each group
// adds its count of non-zero entries to its row's link count (an integer sum, so its order
// does not matter).
__kernel __attribute__((reqd_work_group_size(FORMFACTOR_GROUP_WIDTH, 1, 1))) void formfactor_matrix(
    PARAMS_OF(FORMFACTOR_MATRIX_ARGS)) {
  __local int links;
  int sender = get_global_id(0);
  int receiver = row_begin + get_global_id(1);
  if (get_local_id(0) == 0) links = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  bool inside = receiver < row_end && sender < row_stride;
  float k = inside && sender < n
                ? element_coupling(receiver, sender, form_factor_kind, receiver_samples, rays,
                                   NAMES_OF(COUPLING_ARGS))
                : 0.0f;
  if (k > 0.0f) atomic_inc(&links);
  if (inside) band[(size_t)(receiver - band_first_row) * row_stride + sender] = k;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (get_local_id(0) == 0 && links > 0 && receiver < row_end)
    atomic_add(&row_links[receiver], links);
}
