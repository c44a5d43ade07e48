// The argument lists of the device's building blocks, in the form of shared/kernel_args.h: the
// prefix sums (kernels/scan.cl), the deterministic sums (reduce.cl) and the copies the
// benchmarks time (copy.cl). Each kernel's signature is PARAMS_OF its list, and the host binds
// its arguments by these names (host/solve/opencl/kernel_signatures.h).
#ifndef RADIOSITY_PRIMITIVE_KERNEL_ARGS_H
#define RADIOSITY_PRIMITIVE_KERNEL_ARGS_H

#include "shared/kernel_args.h"

// scan.cl
#define SCAN_BLOCKS_ARGS(V, R, W) \
  V(uint, count), V(int, single), R(uint, in), W(uint, out), W(uint, block_totals)
#define ADD_BLOCK_OFFSETS_ARGS(V, R, W) V(uint, count), W(uint, out), R(uint, block_offsets)
#define ADD_BLOCK_PREFIX_ARGS(V, R, W) \
  V(uint, count), V(uint, blocks), W(uint, out), R(uint, block_totals)

// reduce.cl
#define REDUCE_SUM_ARGS(V, R, W) V(int, count), R(float, values), W(float, group_sums)
#define REDUCE_SUM4_ARGS(V, R, W) V(int, count), R(float4, values), W(float4, group_sums)

// copy.cl: a float4 copy, and the same beside fourteen more buffers it holds (_HELD) or writes
// (_WRITTEN) the first value of.
#define COPY_FLOAT4_ARGS(V, R, W) R(float4, from), W(float4, to)
#define FOURTEEN_BUFFERS(B)                                                                  \
  B(float, b0), B(float, b1), B(float, b2), B(float, b3), B(float, b4), B(float, b5),         \
      B(float, b6), B(float, b7), B(float, b8), B(float, b9), B(float, b10), B(float, b11), \
      B(float, b12), B(float, b13)
#define COPY_FLOAT4_BESIDE_BUFFERS_ARGS(V, R, W) COPY_FLOAT4_ARGS(V, R, W), FOURTEEN_BUFFERS(R)
#define COPY_FLOAT4_INTO_BUFFERS_ARGS(V, R, W) COPY_FLOAT4_ARGS(V, R, W), FOURTEEN_BUFFERS(W)

#endif  // RADIOSITY_PRIMITIVE_KERNEL_ARGS_H
