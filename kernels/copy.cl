// A plain float4 copy: the benchmark's measure of the device's achievable memory bandwidth.
__kernel void copy_float4(__global const float4* from, __global float4* to) {
  size_t i = get_global_id(0);
  to[i] = from[i];
}

// The same copy with fourteen more buffer arguments it does not touch: what a launch's
// arguments cost the host (the hierarchical solver's kernels take 5 to 23 buffers).
__kernel void copy_float4_beside_buffers(__global const float4* from, __global float4* to,
                                         __global const float* b0, __global const float* b1,
                                         __global const float* b2, __global const float* b3,
                                         __global const float* b4, __global const float* b5,
                                         __global const float* b6, __global const float* b7,
                                         __global const float* b8, __global const float* b9,
                                         __global const float* b10, __global const float* b11,
                                         __global const float* b12, __global const float* b13) {
  size_t i = get_global_id(0);
  to[i] = from[i];
}
