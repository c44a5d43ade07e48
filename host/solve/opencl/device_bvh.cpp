// DeviceBvh: the polygon BVH (PolygonBvh's flat arrays) as device buffers, for BVH_ARGS.
#include "solve/opencl/device_bvh.h"

#include "solve/opencl/device_upload.h"

namespace radiosity {

DeviceBvh::DeviceBvh(ClRuntime& runtime, const PolygonBvh* bvh) {
  std::vector<cl_float4> node_lower, node_upper, face_planes, edge_planes;
  std::vector<cl_int2> node_links, face_edges;
  std::vector<cl_int> primitive_order, polygon_faces{0};
  if (bvh) {
    for (const BvhNode& node : bvh->nodes()) {
      node_lower.push_back(float4_of(node.lower));
      node_upper.push_back(float4_of(node.upper));
      node_links.push_back({{node.first, node.count}});
    }
    primitive_order.assign(bvh->primitive_order().begin(), bvh->primitive_order().end());
    polygon_faces.assign(bvh->polygon_faces().begin(), bvh->polygon_faces().end());
    for (const PolygonBvh::Face& face : bvh->faces()) {
      face_planes.push_back(float4_of(face.normal, face.offset));
      face_edges.push_back({{face.first_edge, face.edge_count}});
    }
    for (const PolygonBvh::EdgePlane& edge : bvh->edges()) {
      edge_planes.push_back(float4_of(edge.inward, edge.offset));
    }
  }
  size_t& bytes = bytes_uploaded;
  node_lower_ = upload(runtime, node_lower, "BVH nodes", bytes);
  node_upper_ = upload(runtime, node_upper, "BVH nodes", bytes);
  node_links_ = upload(runtime, node_links, "BVH nodes", bytes);
  primitive_order_ = upload(runtime, primitive_order, "BVH polygon order", bytes);
  polygon_faces_ = upload(runtime, polygon_faces, "BVH polygon faces", bytes);
  face_planes_ = upload(runtime, face_planes, "BVH face planes", bytes);
  face_edges_ = upload(runtime, face_edges, "BVH face edges", bytes);
  edge_planes_ = upload(runtime, edge_planes, "BVH edge planes", bytes);
}

int DeviceBvh::bind(cl::Kernel& kernel, int first) const {
  int index = first;
  for (const cl::Buffer* buffer : {&node_lower_, &node_upper_, &node_links_, &primitive_order_,
                                   &polygon_faces_, &face_planes_, &face_edges_, &edge_planes_}) {
    CL_CHECK(kernel.setArg(index++, *buffer));
  }
  return index;
}

}  // namespace radiosity
