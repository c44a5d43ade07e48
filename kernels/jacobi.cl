// One Jacobi sweep, B' = E + rho K B, over the rows of one matrix band: a work-group per row,
// float4 reads along the row and a fixed tree in local memory, so each row's sum has the same order
// on every run.

#ifndef SWEEP_GROUP_SIZE
#define SWEEP_GROUP_SIZE 256
#endif

__kernel __attribute__((reqd_work_group_size(SWEEP_GROUP_SIZE, 1, 1))) void jacobi_sweep(
    int n, int row_stride, int band_first_row, __global const float* band,
    __global const float* b_red, __global const float* b_green, __global const float* b_blue,
    __global const float4* emission, __global const float4* reflectance,
    __global const float* areas, __global float* next_red, __global float* next_green,
    __global float* next_blue, __global float* weighted_change) {
  __local float3 partial[SWEEP_GROUP_SIZE];
  int band_row = get_group_id(0);
  int row = band_first_row + band_row;
  int local_id = get_local_id(0);
  __global const float4* k = (__global const float4*)(band + (size_t)band_row * row_stride);
  __global const float4* red = (__global const float4*)b_red;
  __global const float4* green = (__global const float4*)b_green;
  __global const float4* blue = (__global const float4*)b_blue;
  float3 sum = (float3)(0.0f);
  for (int j = local_id; j < row_stride / 4; j += SWEEP_GROUP_SIZE) {
    float4 kj = k[j];
    sum += (float3)(dot(kj, red[j]), dot(kj, green[j]), dot(kj, blue[j]));
  }
  partial[local_id] = sum;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int span = SWEEP_GROUP_SIZE / 2; span > 0; span >>= 1) {
    if (local_id < span) partial[local_id] += partial[local_id + span];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (local_id == 0) {
    float3 previous = (float3)(b_red[row], b_green[row], b_blue[row]);
    float3 next = emission[row].xyz + reflectance[row].xyz * partial[0];
    next_red[row] = next.x;
    next_green[row] = next.y;
    next_blue[row] = next.z;
    float3 change = fabs(next - previous);
    weighted_change[row] = areas[row] * (change.x + change.y + change.z);
  }
}
