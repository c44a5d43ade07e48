// A plain float4 copy: the benchmark's measure of the device's achievable memory bandwidth.

#include "shared/primitive_kernel_args.h"

__kernel void copy_float4(PARAMS_OF(COPY_FLOAT4_ARGS)) {
  size_t i = get_global_id(0);
  to[i] = from[i];
}

// The same copy with fourteen more buffer arguments it does not touch: what a launch's
// arguments cost the host (the hierarchical solver's kernels take 5 to 23 buffers).
__kernel void copy_float4_beside_buffers(PARAMS_OF(COPY_FLOAT4_BESIDE_BUFFERS_ARGS)) {
  size_t i = get_global_id(0);
  to[i] = from[i];
}

// The same copy with fourteen more buffer arguments, each of which its first work-item writes:
// whether a buffer the device writes costs a launch more than one it only holds (the solver's
// kernels write most of theirs).
#define WRITE_FIRST(type, name) name[0] = v
__kernel void copy_float4_into_buffers(PARAMS_OF(COPY_FLOAT4_INTO_BUFFERS_ARGS)) {
  size_t i = get_global_id(0);
  to[i] = from[i];
  if (i == 0) {
    float v = from[0].x;
    FOURTEEN_BUFFERS(WRITE_FIRST);
  }
}
