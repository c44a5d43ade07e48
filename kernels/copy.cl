// A plain float4 copy: the benchmark's measure of the device's achievable memory bandwidth.
__kernel void copy_float4(__global const float4* from, __global float4* to) {
  size_t i = get_global_id(0);
  to[i] = from[i];
}
