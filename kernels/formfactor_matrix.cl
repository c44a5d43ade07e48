// The gather matrix K_ij = F_ij V_ij, one work-item per entry, a band of rows per launch.

// Rows are padded to a multiple of 4 floats (row_stride) so sweeps can read them as float4;
// `band` holds rows band_first_row onwards (the matrix may span several buffers).
__kernel void formfactor_matrix(int n, int row_stride, int row_begin, int row_end, int kind,
                                int receiver_samples, int rays, MESH_ARGS, BVH_ARGS,
                                __global float* band, int band_first_row) {
  int sender = get_global_id(0);
  int receiver = row_begin + get_global_id(1);
  if (receiver >= row_end || sender >= row_stride) return;
  float k = sender < n ? element_coupling(receiver, sender, kind, receiver_samples, rays,
                                          MESH_PASS, BVH_PASS)
                       : 0.0f;
  band[(size_t)(receiver - band_first_row) * row_stride + sender] = k;
}
