// DeviceScene: the mesh, its materials and the polygon BVH uploaded as flat device buffers.
#include "solve/opencl/device_scene.h"

namespace radiosity {

namespace {

cl_float4 float4_of(const glm::dvec3& v, double w = 0.0) {
  return {{static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z),
           static_cast<float>(w)}};
}

}  // namespace

template <typename T>
cl::Buffer DeviceScene::upload(ClRuntime& runtime, const std::vector<T>& values, const char* what) {
  const size_t bytes = values.size() * sizeof(T);
  cl::Buffer buffer = runtime.allocate(bytes, what, CL_MEM_READ_ONLY);
  if (bytes > 0) {
    CL_CHECK(runtime.queue().enqueueWriteBuffer(buffer, CL_TRUE, 0, bytes, values.data()));
  }
  bytes_uploaded += bytes;
  return buffer;
}

DeviceScene::DeviceScene(ClRuntime& runtime, const RadiosityProblem& problem, const PolygonBvh* bvh)
    : size_(static_cast<int>(problem.size())) {
  const Mesh& mesh = problem.mesh;
  std::vector<cl_float4> corners, normals, centroids, emission_values, reflectance_values;
  std::vector<cl_int> corner_counts, surfaces;
  std::vector<cl_float> area_values;
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    for (int k = 0; k < 4; ++k)
      corners.push_back(float4_of(mesh.corner(e, std::min(k, e.corner_count - 1))));
    corner_counts.push_back(e.corner_count);
    normals.push_back(float4_of(e.normal));
    centroids.push_back(float4_of(e.centroid));
    surfaces.push_back(e.surface);
    area_values.push_back(static_cast<float>(e.area));
    emission_values.push_back(float4_of(problem.emission[i]));
    reflectance_values.push_back(float4_of(problem.reflectance[i]));
  }
  corners_ = upload(runtime, corners, "element corners");
  corner_counts_ = upload(runtime, corner_counts, "element corner counts");
  normals_ = upload(runtime, normals, "element normals");
  centroids_ = upload(runtime, centroids, "element centroids");
  surfaces_ = upload(runtime, surfaces, "element surfaces");
  areas = upload(runtime, area_values, "element areas");
  emission = upload(runtime, emission_values, "element emission");
  reflectance = upload(runtime, reflectance_values, "element reflectance");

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
  node_lower_ = upload(runtime, node_lower, "BVH nodes");
  node_upper_ = upload(runtime, node_upper, "BVH nodes");
  node_links_ = upload(runtime, node_links, "BVH nodes");
  primitive_order_ = upload(runtime, primitive_order, "BVH polygon order");
  polygon_faces_ = upload(runtime, polygon_faces, "BVH polygon faces");
  face_planes_ = upload(runtime, face_planes, "BVH face planes");
  face_edges_ = upload(runtime, face_edges, "BVH face edges");
  edge_planes_ = upload(runtime, edge_planes, "BVH edge planes");
}

int DeviceScene::bind_geometry(cl::Kernel& kernel, int first) const {
  int index = first;
  for (const cl::Buffer* buffer :
       {&corners_, &corner_counts_, &normals_, &centroids_, &areas, &surfaces_, &node_lower_,
        &node_upper_, &node_links_, &primitive_order_, &polygon_faces_, &face_planes_, &face_edges_,
        &edge_planes_}) {
    CL_CHECK(kernel.setArg(index++, *buffer));
  }
  return index;
}

}  // namespace radiosity
