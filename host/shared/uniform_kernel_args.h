// The argument lists of the solvers on a uniform mesh (kernels/formfactor_matrix.cl, jacobi.cl
// and progressive.cl), in the form of shared/kernel_args.h: each kernel's signature is PARAMS_OF
// its list, and the host binds its arguments by these names (host/solve/opencl/kernel_signatures.h).
// The kernels' comments say what each argument holds.
#ifndef RADIOSITY_UNIFORM_KERNEL_ARGS_H
#define RADIOSITY_UNIFORM_KERNEL_ARGS_H

#include "shared/kernel_args.h"

// formfactor_matrix.cl
#define FORMFACTOR_MATRIX_ARGS(V, R, W)                                                       \
  V(int, n), V(int, row_stride), V(int, row_begin), V(int, row_end),                          \
      FORM_FACTOR_SETTING_ARGS(V, R, W), COUPLING_ARGS(V, R, W), W(float, band),              \
      V(int, band_first_row), W(int, row_links)

// jacobi.cl
#define JACOBI_SWEEP_ARGS(V, R, W)                                                            \
  V(int, n), V(int, row_stride), V(int, band_first_row), R(float, band), R(float, b_red),     \
      R(float, b_green), R(float, b_blue), R(float4, emission), R(float4, reflectance),       \
      R(float, areas), W(float, next_red), W(float, next_green), W(float, next_blue),         \
      W(float4, row_sums), W(float4, gains), W(float4, escapes)
#define JACOBI_AMBIENT_ARGS(V, R, W) \
  V(int, n), V(float4, scale), R(float4, gains), W(float, red), W(float, green), W(float, blue)

// progressive.cl
#define SELECT_IN_GROUPS_ARGS(V, R, W)                                              \
  V(int, n), R(float4, unshot), R(float, areas), W(float, group_power), W(int, group_index)
#define SELECT_SHOOTER_ARGS(V, R, W)                                                       \
  V(int, groups), R(float, group_power), R(int, group_index), W(float4, unshot),           \
      W(int, shooter), W(float4, shot), W(int, has_shot)
#define SHOOT_ARGS(V, R, W)                                                                     \
  V(int, n), FORM_FACTOR_SETTING_ARGS(V, R, W), COUPLING_ARGS(V, R, W), R(float4, reflectance), \
      R(int, shooter), R(float4, shot), W(float4, radiosity), W(float4, radiosity_lost),        \
      W(float4, unshot), W(uint, links)
#define UNSHOT_POWER_ARGS(V, R, W) \
  V(int, n), R(float4, unshot), R(float, areas), W(float, power)

#endif  // RADIOSITY_UNIFORM_KERNEL_ARGS_H
