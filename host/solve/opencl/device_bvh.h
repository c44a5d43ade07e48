// DeviceBvh: the polygon BVH (PolygonBvh's flat arrays) as the two device buffers of BVH_ARGS.
#pragma once

#include "cl/runtime.h"
#include "solve/opencl/device_array.h"
#include "visibility/bvh.h"

namespace radiosity {

class DeviceBvh {
 public:
  // bvh may be null when nothing occludes; the kernels then get a BVH of no node.
  DeviceBvh(ClRuntime& runtime, const PolygonBvh* bvh);

  // Named as BVH_ARGS (shared/kernel_args.h) names them: kernels bind them by name
  // (kernel_binding.h).
  DeviceBuffer<cl_float4> bvh_vectors;
  DeviceBuffer<cl_int> bvh_indices;

  size_t bytes_uploaded = 0;
};

}  // namespace radiosity
