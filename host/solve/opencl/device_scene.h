// DeviceScene: the mesh, its materials and the polygon BVH uploaded as flat device buffers.
#pragma once

#include <vector>

#include "cl/runtime.h"
#include "solve/opencl/device_array.h"
#include "mesh/mesh.h"
#include "solve/opencl/device_bvh.h"
#include "solve/problem.h"
#include "visibility/bvh.h"

namespace radiosity {

// Its arrays are named as the kernels' argument lists name them (COUPLING_ARGS of
// shared/kernel_args.h, the materials of shared/uniform_kernel_args.h), for kernels that bind
// them by name (BoundKernel::set_from the scene and its bvh).
class DeviceScene {
 public:
  // polygon_bvh may be null when nothing occludes; the kernels then get empty BVH buffers.
  DeviceScene(ClRuntime& runtime, const RadiosityProblem& problem, const PolygonBvh* polygon_bvh);

  int size() const { return size_; }

  DeviceBuffer<cl_float4> corners;  // 4 per element, a triangle's last corner repeated
  DeviceBuffer<cl_int> corner_counts;
  DeviceBuffer<cl_float4> normals, centroids;
  DeviceBuffer<cl_float> areas;
  DeviceBuffer<cl_int> surfaces;
  DeviceBuffer<cl_float> near_scales;
  DeviceBuffer<cl_float4> emission, reflectance;
  DeviceBvh bvh;
  size_t bytes_uploaded = 0;

 private:
  int size_ = 0;
};

}  // namespace radiosity
