// DeviceScene: the mesh, its materials and the polygon BVH uploaded as flat device buffers.
#include "solve/opencl/device_scene.h"

#include <algorithm>
#include <type_traits>

#include "solve/opencl/device_upload.h"

namespace radiosity {

DeviceScene::DeviceScene(ClRuntime& runtime, const RadiosityProblem& problem,
                         const PolygonBvh* polygon_bvh)
    : bvh(runtime, polygon_bvh), size_(static_cast<int>(problem.size())) {
  const Mesh& mesh = problem.mesh;
  std::vector<cl_float4> corner_values, normal_values, centroid_values, emission_values,
      reflectance_values;
  std::vector<cl_int> count_values, surface_values;
  std::vector<cl_float> area_values, near_values;
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    for (int k = 0; k < 4; ++k)
      corner_values.push_back(float4_of(mesh.corner(e, std::min(k, e.corner_count - 1))));
    count_values.push_back(e.corner_count);
    normal_values.push_back(float4_of(e.normal));
    centroid_values.push_back(float4_of(e.centroid));
    surface_values.push_back(e.surface);
    area_values.push_back(static_cast<float>(e.area));
    near_values.push_back(static_cast<float>(problem.near_scale[i]));
    emission_values.push_back(float4_of(problem.emission[i]));
    reflectance_values.push_back(float4_of(problem.reflectance[i]));
  }
  size_t& bytes = bytes_uploaded;
  const auto typed = [&](const auto& values, const char* what) {
    using T = typename std::decay_t<decltype(values)>::value_type;
    return DeviceBuffer<T>(upload(runtime, values, what, bytes));
  };
  corners = typed(corner_values, "element corners");
  corner_counts = typed(count_values, "element corner counts");
  normals = typed(normal_values, "element normals");
  centroids = typed(centroid_values, "element centroids");
  surfaces = typed(surface_values, "element surfaces");
  areas = typed(area_values, "element areas");
  near_scales = typed(near_values, "element near-field scales");
  emission = typed(emission_values, "element emission");
  reflectance = typed(reflectance_values, "element reflectance");
  bytes_uploaded += bvh.bytes_uploaded;
}

}  // namespace radiosity
