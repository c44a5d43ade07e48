// DeviceScene: the mesh, its materials and the polygon BVH uploaded as flat device buffers.
#pragma once

#include <vector>

#include "cl/runtime.h"
#include "mesh/mesh.h"
#include "solve/opencl/device_bvh.h"
#include "solve/problem.h"
#include "visibility/bvh.h"

namespace radiosity {

class DeviceScene {
 public:
  // bvh may be null when nothing occludes; the kernels then get empty BVH buffers.
  DeviceScene(ClRuntime& runtime, const RadiosityProblem& problem, const PolygonBvh* bvh);

  int size() const { return size_; }
  // Binds the COUPLING_ARGS of common.cl (the geometry, then the near-field scales) at `first`;
  // returns the next free argument index.
  int bind_coupling(cl::Kernel& kernel, int first) const;

  cl::Buffer emission, reflectance, areas;  // float4, float4, float per element
  size_t bytes_uploaded = 0;

 private:
  // Binds the MESH_ARGS of common.cl at `first` and the BVH_ARGS after them; returns the next
  // free argument index.
  int bind_geometry(cl::Kernel& kernel, int first) const;

  int size_ = 0;
  DeviceBvh bvh_;
  cl::Buffer corners_, corner_counts_, normals_, centroids_, surfaces_, near_scales_;
};

}  // namespace radiosity
