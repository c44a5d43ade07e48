// DeviceBvh: the polygon BVH (PolygonBvh's flat arrays) as the two device buffers of BVH_ARGS.
#include "solve/opencl/device_bvh.h"

#include "solve/opencl/device_upload.h"

namespace radiosity {

namespace {

// Where bvh_indices' header names each array's start (BVH_*_AT of kernels/common.cl).
enum BvhHeader : int {
  kFacePlanesAt = 0,
  kEdgePlanesAt = 1,
  kOrderAt = 2,
  kPolygonFacesAt = 3,
  kFaceEdgesAt = 4,
  kHeaderSize = 8,
};

}  // namespace

DeviceBvh::DeviceBvh(ClRuntime& runtime, const PolygonBvh* bvh) {
  std::vector<cl_float4> vectors;
  std::vector<cl_int> indices(kHeaderSize, 0);
  if (bvh) {
    for (const BvhNode& node : bvh->nodes()) {
      vectors.push_back(float4_of(node.lower));
      vectors.push_back(float4_of(node.upper));
      indices.push_back(node.first);
      indices.push_back(node.count);
    }
    indices[kFacePlanesAt] = static_cast<cl_int>(vectors.size());
    for (const PolygonBvh::Face& face : bvh->faces()) {
      vectors.push_back(float4_of(face.normal, face.offset));
    }
    indices[kEdgePlanesAt] = static_cast<cl_int>(vectors.size());
    for (const PolygonBvh::EdgePlane& edge : bvh->edges()) {
      vectors.push_back(float4_of(edge.inward, edge.offset));
    }
    indices[kOrderAt] = static_cast<cl_int>(indices.size());
    indices.insert(indices.end(), bvh->primitive_order().begin(), bvh->primitive_order().end());
    indices[kPolygonFacesAt] = static_cast<cl_int>(indices.size());
    indices.insert(indices.end(), bvh->polygon_faces().begin(), bvh->polygon_faces().end());
    // The face pairs are read as int2: they start at an even index.
    if (indices.size() % 2) indices.push_back(0);
    indices[kFaceEdgesAt] = static_cast<cl_int>(indices.size());
    for (const PolygonBvh::Face& face : bvh->faces()) {
      indices.push_back(face.first_edge);
      indices.push_back(face.edge_count);
    }
  } else {
    indices[kOrderAt] = indices[kPolygonFacesAt] = indices[kFaceEdgesAt] = kHeaderSize;
    indices.push_back(0);  // the end of the faces of no polygon
  }
  bvh_vectors =
      DeviceBuffer<cl_float4>(upload(runtime, vectors, "BVH nodes and planes", bytes_uploaded));
  bvh_indices = DeviceBuffer<cl_int>(upload(runtime, indices, "BVH indices", bytes_uploaded));
}

}  // namespace radiosity
