// DeviceBvh: the polygon BVH (PolygonBvh's flat arrays) as the two device buffers of BVH_ARGS.
#pragma once

#include "cl/runtime.h"
#include "solve/opencl/kernel_setup.h"
#include "visibility/bvh.h"

namespace radiosity {

class DeviceBvh {
 public:
  // bvh may be null when nothing occludes; the kernels then get a BVH of no node.
  DeviceBvh(ClRuntime& runtime, const PolygonBvh* bvh);

  // Binds the BVH_ARGS of common.cl from argument `first`; returns the next free index.
  template <typename Kernel>
  int bind(Kernel& kernel, int first) const {
    return set_args(kernel, first, vectors_, indices_);
  }

  size_t bytes_uploaded = 0;

 private:
  cl::Buffer vectors_, indices_;
};

}  // namespace radiosity
