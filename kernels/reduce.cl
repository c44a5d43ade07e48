// Deterministic sums: a fixed-shape tree per work-group, then again over the group sums.

#include "shared/primitive_kernel_args.h"

#ifndef REDUCE_GROUP_SIZE
#define REDUCE_GROUP_SIZE 256
#endif

// Each group adds REDUCE_GROUP_SIZE * 2 consecutive values pairwise; the result of the same
// input is the same bits on the same device, whatever the scheduling. One definition makes the
// float kernel and the float4 one (each lane its own sum: four sums in one pass).
#define REDUCE_SUM_KERNEL(name, type, args)                                                   \
  __kernel __attribute__((reqd_work_group_size(REDUCE_GROUP_SIZE, 1, 1))) void name(          \
      PARAMS_OF(args)) {                                                                      \
    __local type partial[REDUCE_GROUP_SIZE];                                                  \
    int local_id = get_local_id(0);                                                           \
    int first = get_group_id(0) * REDUCE_GROUP_SIZE * 2 + local_id;                           \
    type a = first < count ? values[first] : (type)(0.0f);                                    \
    type b = first + REDUCE_GROUP_SIZE < count ? values[first + REDUCE_GROUP_SIZE] : (type)(0.0f); \
    partial[local_id] = a + b;                                                                \
    barrier(CLK_LOCAL_MEM_FENCE);                                                             \
    for (int span = REDUCE_GROUP_SIZE / 2; span > 0; span >>= 1) {                            \
      if (local_id < span) partial[local_id] += partial[local_id + span];                     \
      barrier(CLK_LOCAL_MEM_FENCE);                                                           \
    }                                                                                         \
    if (local_id == 0) group_sums[get_group_id(0)] = partial[0];                              \
  }

REDUCE_SUM_KERNEL(reduce_sum, float, REDUCE_SUM_ARGS)
REDUCE_SUM_KERNEL(reduce_sum4, float4, REDUCE_SUM4_ARGS)
