// The OpenCL backend: full-matrix Jacobi and progressive refinement on any OpenCL 1.2 device.
#pragma once

#include "cl/runtime.h"
#include "solve/problem.h"
#include "solve/settings.h"
#include "solve/solution.h"
#include "visibility/bvh.h"

namespace radiosity {

// Jacobi (matrix on the device) or progressive (form factors on the fly). bvh null: no
// occlusion test. Throws InputError when the device cannot hold the work, naming the bytes.
Solution solve_opencl(ClRuntime& runtime, const RadiosityProblem& problem, const PolygonBvh* bvh,
                      const SolveSettings& settings);

// Rows of the gather matrix are padded to a multiple of 4 floats for float4 reads.
inline size_t padded_row_length(size_t n) { return (n + 3) / 4 * 4; }

}  // namespace radiosity
