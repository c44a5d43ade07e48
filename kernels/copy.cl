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

// The same copy with fourteen more buffer arguments, each of which its first work-item writes:
// whether a buffer the device writes costs a launch more than one it only holds (the solver's
// kernels write most of theirs).
__kernel void copy_float4_into_buffers(__global const float4* from, __global float4* to,
                                       __global float* b0, __global float* b1, __global float* b2,
                                       __global float* b3, __global float* b4, __global float* b5,
                                       __global float* b6, __global float* b7, __global float* b8,
                                       __global float* b9, __global float* b10, __global float* b11,
                                       __global float* b12, __global float* b13) {
  size_t i = get_global_id(0);
  to[i] = from[i];
  if (i == 0) {
    float v = from[0].x;
    b0[0] = v;
    b1[0] = v;
    b2[0] = v;
    b3[0] = v;
    b4[0] = v;
    b5[0] = v;
    b6[0] = v;
    b7[0] = v;
    b8[0] = v;
    b9[0] = v;
    b10[0] = v;
    b11[0] = v;
    b12[0] = v;
    b13[0] = v;
  }
}
