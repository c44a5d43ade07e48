// LiveSession: the resident solve of `radiosity serve` and what the page is sent of it.
#include "live/live_session.h"

#include <algorithm>
#include <set>

#include "live/base64.h"
#include "output/gltf_file.h"
#include "util/clock.h"
#include "util/numbers.h"

namespace radiosity {

namespace {

using nlohmann::json;

json rgb(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

LiveSession::LiveSession(Scene scene, const SolveSettings& settings, ClRuntime* runtime,
                         std::optional<Camera> camera, double aspect_ratio)
    : solve_(std::move(scene), settings, runtime),
      camera_(std::move(camera)),
      aspect_ratio_(aspect_ratio),
      threads_(settings.threads) {
  for (const Material& material : materials()) {
    lights_.push_back(LightState::of(material));
    emitted_.push_back(material.emits());
  }
  take(solve_.solve(nullptr));
}

json LiveSession::description() const {
  json list = json::array();
  for (size_t i = 0; i < materials().size(); ++i) {
    const Material& material = materials()[i];
    list.push_back({{"index", i},
                    {"name", material.name},
                    {"reflectance", rgb(material.reflectance)},
                    {"colour", rgb(lights_[i].colour)},
                    {"intensity", lights_[i].intensity},
                    {"on", lights_[i].on},
                    {"light", static_cast<bool>(emitted_[i])}});
  }
  return {{"materials", list},
          {"mesh_version", mesh_version_},
          {"exposure_scale", exposure_scale_.value_or(1.0)}};
}

void LiveSession::apply(const std::vector<MaterialChange>& changes) {
  std::vector<LightState> lights = lights_;
  std::vector<Material> next = materials();
  for (const MaterialChange& change : changes) {
    LightState& light = lights[change.material];
    Material& material = next[change.material];
    if (change.colour) light.colour = *change.colour;
    if (change.intensity) light.intensity = *change.intensity;
    if (change.on) light.on = *change.on;
    if (change.reflectance) material.reflectance = *change.reflectance;
    material.emission = light.emission();
  }
  // One material at a time, undone in reverse where one is refused, so none or all apply.
  std::set<size_t> touched;
  for (const MaterialChange& change : changes) touched.insert(change.material);
  const std::vector<size_t> order(touched.begin(), touched.end());
  const std::vector<Material> before = materials();
  size_t done = 0;
  try {
    for (; done < order.size(); ++done) solve_.set_material(order[done], next[order[done]]);
  } catch (...) {
    while (done-- > 0) solve_.set_material(order[done], before[order[done]]);
    throw;
  }
  lights_ = lights;
  for (size_t i = 0; i < next.size(); ++i) emitted_[i] = emitted_[i] || next[i].emits();
  pending_ = true;
}

json LiveSession::solve(const std::function<void(long long, double)>& progress) {
  const auto start = Clock::now();
  const HierarchicalResult& result = solve_.solve(progress);
  const double solve_seconds = seconds_since(start);
  const auto update_start = Clock::now();
  json update = take(result);
  update["solve_s"] = solve_seconds;
  update["update_s"] = seconds_since(update_start);
  update["timings_s"] = result.solution.timings_s;
  return update;
}

std::string LiveSession::model_glb() const {
  return glb_bytes(exported_, camera_, aspect_ratio_);
}

json LiveSession::take(const HierarchicalResult& result) {
  pending_ = false;
  const Solution& solution = result.solution;
  const Mesh& leaves = result.leaves;
  // A new B on the same leaves is blended into the field the leaves made (the welding and
  // T-vertices found once per mesh).
  const bool mesh_changed = solve_.leaves_version() != mesh_version_;
  if (mesh_changed) {
    mesh_version_ = solve_.leaves_version();
    field_ = vertex_field(leaves, solution.radiosity);
    exported_ = exported_mesh(leaves, field_, solution.radiosity, 0.0);
    if (!exposure_scale_) exposure_scale_ = exported_.exposure_scale;
  }
  exported_.exposure_scale = *exposure_scale_;
  set_vertex_radiance(exported_, field_, solution.radiosity, threads_);

  double radiated = 0.0;
  for (size_t i = 0; i < leaves.elements.size(); ++i) {
    radiated += leaves.elements[i].area * channel_sum(solution.radiosity[i]);
  }
  json update = {{"mesh_changed", mesh_changed},
                 {"mesh_version", mesh_version_},
                 {"iterations", solution.iterations},
                 {"residual", solution.residual},
                 {"converged", solution.converged},
                 {"radiated_power", radiated},
                 {"leaves", leaves.elements.size()},
                 {"links", solution.links}};
  if (!mesh_changed) {
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "the page reads packed float triples");
    update["radiance"] =
        base64(exported_.radiance.data(), exported_.radiance.size() * sizeof(glm::vec3));
  }
  return update;
}

}  // namespace radiosity
