// The gather matrix K_ij = F_ij V_ij, one work-item per entry, a band of rows per launch.

// Rows are padded to a multiple of 4 floats (row_stride) so sweeps can read them as float4.
__kernel void formfactor_matrix(int n, int row_stride, int row_begin, int row_end, int kind,
                                int receiver_samples, int rays, MESH_ARGS, BVH_ARGS,
                                __global float* matrix) {
  int sender = get_global_id(0);
  int receiver = row_begin + get_global_id(1);
  if (receiver >= row_end || sender >= row_stride) return;
  float k = sender < n ? element_coupling(receiver, sender, kind, receiver_samples, rays,
                                          MESH_PASS, BVH_PASS)
                       : 0.0f;
  matrix[(size_t)receiver * row_stride + sender] = k;
}
