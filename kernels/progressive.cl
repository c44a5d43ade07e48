// Progressive refinement on the device: pick the shooter (argmax of unshot power), shoot its
// unshot radiosity to every receiver with form factors computed on the fly (no matrix).

#include "shared/uniform_kernel_args.h"
#include "common.cl"

#ifndef SELECT_GROUP_SIZE
#define SELECT_GROUP_SIZE 256
#endif

// The larger power wins; equal powers go to the lower index, as on the CPU.
inline bool better(float power, int index, float best_power, int best_index) {
  return power > best_power || (power == best_power && index < best_index);
}

inline void argmax_in_group(float* power, int* index, __local float* powers, __local int* indices) {
  int local_id = get_local_id(0);
  powers[local_id] = *power;
  indices[local_id] = *index;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int span = SELECT_GROUP_SIZE / 2; span > 0; span >>= 1) {
    if (local_id < span && better(powers[local_id + span], indices[local_id + span],
                                  powers[local_id], indices[local_id])) {
      powers[local_id] = powers[local_id + span];
      indices[local_id] = indices[local_id + span];
    }
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  *power = powers[0];
  *index = indices[0];
}

// Stage 1: the best element of each group's strided share of [0, n).
__kernel __attribute__((reqd_work_group_size(SELECT_GROUP_SIZE, 1, 1))) void select_in_groups(
    PARAMS_OF(SELECT_IN_GROUPS_ARGS)) {
  __local float powers[SELECT_GROUP_SIZE];
  __local int indices[SELECT_GROUP_SIZE];
  float best_power = -1.0f;
  int best_index = n;
  for (int i = get_global_id(0); i < n; i += get_global_size(0)) {
    float4 u = unshot[i];
    float power = areas[i] * (u.x + u.y + u.z);
    if (better(power, i, best_power, best_index)) {
      best_power = power;
      best_index = i;
    }
  }
  argmax_in_group(&best_power, &best_index, powers, indices);
  if (get_local_id(0) == 0) {
    group_power[get_group_id(0)] = best_power;
    group_index[get_group_id(0)] = best_index;
  }
}

// Stage 2 (one group): the shooter, its unshot radiosity moved into `shot`, its unshot cleared.
// shooter[1] says whether it shoots for the first time (its links are then counted).
__kernel __attribute__((reqd_work_group_size(SELECT_GROUP_SIZE, 1, 1))) void select_shooter(
    PARAMS_OF(SELECT_SHOOTER_ARGS)) {
  __local float powers[SELECT_GROUP_SIZE];
  __local int indices[SELECT_GROUP_SIZE];
  float best_power = -1.0f;
  int best_index = 0x7fffffff;
  for (int g = get_local_id(0); g < groups; g += SELECT_GROUP_SIZE) {
    if (better(group_power[g], group_index[g], best_power, best_index)) {
      best_power = group_power[g];
      best_index = group_index[g];
    }
  }
  argmax_in_group(&best_power, &best_index, powers, indices);
  if (get_local_id(0) == 0) {
    shooter[0] = best_index;
    shooter[1] = !has_shot[best_index];
    has_shot[best_index] = 1;
    shot[0] = unshot[best_index];
    unshot[best_index] = (float4)(0.0f);
  }
}

// Every receiver j gathers rho_j K_j,shooter times the shot radiosity. A bright room takes
// hundreds of thousands of shots, each a small addition to B: B is summed with Kahan's
// compensation (what each float addition lost is kept in radiosity_lost and added back with the
// next), else the losses pile up (-0.13% at rho 0.99 on 864 elements). The unshot radiosity is
// shot on and cleared, so its rounding does not pile up.
__kernel void shoot(PARAMS_OF(SHOOT_ARGS)) {
  int receiver = get_global_id(0);
  if (receiver >= n) return;
  int sender = shooter[0];
  float k = element_coupling(receiver, sender, form_factor_kind, receiver_samples, rays,
                             NAMES_OF(COUPLING_ARGS));
  if (k <= 0.0f) return;
  if (shooter[1]) atomic_inc(links);
  float4 received = reflectance[receiver] * (k * shot[0]);
  float4 before = radiosity[receiver];
  float4 addend = received - radiosity_lost[receiver];
  float4 after = before + addend;
  radiosity_lost[receiver] = (after - before) - addend;
  radiosity[receiver] = after;
  unshot[receiver] += received;
}

// A (r + g + b) of the unshot radiosity per element, for the convergence sum.
__kernel void unshot_power(PARAMS_OF(UNSHOT_POWER_ARGS)) {
  int i = get_global_id(0);
  if (i >= n) return;
  float4 u = unshot[i];
  power[i] = areas[i] * (u.x + u.y + u.z);
}
