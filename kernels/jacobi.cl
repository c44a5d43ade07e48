// One Jacobi sweep, B' = E + rho K B, over the rows of one matrix band: a work-group per row,
// float4 reads along the row and a fixed tree in local memory, so each row's sum has the same order
// on every run.

#include "shared/uniform_kernel_args.h"
#include "shared/ambient_correction.h"

#ifndef SWEEP_GROUP_SIZE
#define SWEEP_GROUP_SIZE 256
#endif

// Besides B' the sweep writes, per row, the sums of the ambient step (shared/ambient_correction.h):
// row_sums (A (B' - B) per channel, and A |B' - B| summed over the channels), the row's ambient
// gain rho kappa (kappa the row's sum of K, taken along with the gather) and escapes
// (A (1 - rho kappa) per channel, and A).
__kernel __attribute__((reqd_work_group_size(SWEEP_GROUP_SIZE, 1, 1))) void jacobi_sweep(
    PARAMS_OF(JACOBI_SWEEP_ARGS)) {
  __local float4 partial[SWEEP_GROUP_SIZE];
  int band_row = get_group_id(0);
  int row = band_first_row + band_row;
  int local_id = get_local_id(0);
  __global const float4* k = (__global const float4*)(band + (size_t)band_row * row_stride);
  __global const float4* red = (__global const float4*)b_red;
  __global const float4* green = (__global const float4*)b_green;
  __global const float4* blue = (__global const float4*)b_blue;
  float4 sum = (float4)(0.0f);
  for (int j = local_id; j < row_stride / 4; j += SWEEP_GROUP_SIZE) {
    float4 kj = k[j];
    sum += (float4)(dot(kj, red[j]), dot(kj, green[j]), dot(kj, blue[j]),
                    dot(kj, (float4)(1.0f)));
  }
  partial[local_id] = sum;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int span = SWEEP_GROUP_SIZE / 2; span > 0; span >>= 1) {
    if (local_id < span) partial[local_id] += partial[local_id + span];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (local_id == 0) {
    float3 previous = (float3)(b_red[row], b_green[row], b_blue[row]);
    float3 rho = reflectance[row].xyz;
    float3 next = emission[row].xyz + rho * partial[0].xyz;
    next_red[row] = next.x;
    next_green[row] = next.y;
    next_blue[row] = next.z;
    float area = areas[row];
    float3 step = next - previous;
    float3 change = fabs(step);
    row_sums[row] = (float4)(area * step, area * (change.x + change.y + change.z));
    float3 gain = rho * partial[0].w;
    gains[row] = (float4)(gain, 0.0f);
    escapes[row] = (float4)(area * ((float3)(1.0f) - gain), area);
  }
}

// The ambient step: every row's B gains its ambient gain times the sweep's scale (per channel),
// down to no less than 0 (ambient_step_of).
__kernel void jacobi_ambient(PARAMS_OF(JACOBI_AMBIENT_ARGS)) {
  int i = get_global_id(0);
  if (i >= n) return;
  float4 gain = gains[i];
  red[i] = ambient_step_of(red[i], scale.x, gain.x);
  green[i] = ambient_step_of(green[i], scale.y, gain.y);
  blue[i] = ambient_step_of(blue[i], scale.z, gain.z);
}
