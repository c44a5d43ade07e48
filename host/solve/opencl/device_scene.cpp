// DeviceScene: the mesh, its materials and the polygon BVH uploaded as flat device buffers.
#include "solve/opencl/device_scene.h"

#include "solve/opencl/device_upload.h"

namespace radiosity {

DeviceScene::DeviceScene(ClRuntime& runtime, const RadiosityProblem& problem, const PolygonBvh* bvh)
    : size_(static_cast<int>(problem.size())), bvh_(runtime, bvh) {
  const Mesh& mesh = problem.mesh;
  std::vector<cl_float4> corners, normals, centroids, emission_values, reflectance_values;
  std::vector<cl_int> corner_counts, surfaces;
  std::vector<cl_float> area_values, near_scales;
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    for (int k = 0; k < 4; ++k)
      corners.push_back(float4_of(mesh.corner(e, std::min(k, e.corner_count - 1))));
    corner_counts.push_back(e.corner_count);
    normals.push_back(float4_of(e.normal));
    centroids.push_back(float4_of(e.centroid));
    surfaces.push_back(e.surface);
    area_values.push_back(static_cast<float>(e.area));
    near_scales.push_back(static_cast<float>(problem.near_scale[i]));
    emission_values.push_back(float4_of(problem.emission[i]));
    reflectance_values.push_back(float4_of(problem.reflectance[i]));
  }
  size_t& bytes = bytes_uploaded;
  corners_ = upload(runtime, corners, "element corners", bytes);
  corner_counts_ = upload(runtime, corner_counts, "element corner counts", bytes);
  normals_ = upload(runtime, normals, "element normals", bytes);
  centroids_ = upload(runtime, centroids, "element centroids", bytes);
  surfaces_ = upload(runtime, surfaces, "element surfaces", bytes);
  areas = upload(runtime, area_values, "element areas", bytes);
  near_scales_ = upload(runtime, near_scales, "element near-field scales", bytes);
  emission = upload(runtime, emission_values, "element emission", bytes);
  reflectance = upload(runtime, reflectance_values, "element reflectance", bytes);
  bytes_uploaded += bvh_.bytes_uploaded;
}

int DeviceScene::bind_geometry(cl::Kernel& kernel, int first) const {
  int index = first;
  for (const cl::Buffer* buffer :
       {&corners_, &corner_counts_, &normals_, &centroids_, &areas, &surfaces_}) {
    CL_CHECK(kernel.setArg(index++, *buffer));
  }
  return bvh_.bind(kernel, index);
}

int DeviceScene::bind_coupling(cl::Kernel& kernel, int first) const {
  const int index = bind_geometry(kernel, first);
  CL_CHECK(kernel.setArg(index, near_scales_));
  return index + 1;
}

}  // namespace radiosity
