// DeviceBvh: the polygon BVH (PolygonBvh's flat arrays) as device buffers, for BVH_ARGS.
#pragma once

#include "cl/runtime.h"
#include "visibility/bvh.h"

namespace radiosity {

class DeviceBvh {
 public:
  // bvh may be null when nothing occludes; the kernels then get empty buffers.
  DeviceBvh(ClRuntime& runtime, const PolygonBvh* bvh);

  // Binds the BVH_ARGS of common.cl from argument `first`; returns the next free index.
  int bind(cl::Kernel& kernel, int first) const;

  size_t bytes_uploaded = 0;

 private:
  cl::Buffer node_lower_, node_upper_, node_links_, primitive_order_;
  cl::Buffer polygon_faces_, face_planes_, face_edges_, edge_planes_;
};

}  // namespace radiosity
