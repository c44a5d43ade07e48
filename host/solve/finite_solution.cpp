// Light that never leaves (see the header).
#include "solve/finite_solution.h"

#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "scene/input_error.h"
#include "solve/ambient_correction.h"
#include "solve/cpu/parallel_for.h"
#include "solve/cpu/problem.h"

namespace radiosity {

namespace {

// The channels in which every polygon reflects everything ("red", "red and green" or
// "red, green and blue"), or "". A scene that emits nothing has B = 0 whatever it reflects.
std::string lossless_channels(const Scene& scene) {
  bool emits = false;
  for (const Polygon& p : scene.polygons) emits |= scene.material_of(p).emits();
  if (!emits) return "";
  std::vector<std::string> names;
  for (int c = 0; c < 3; ++c) {
    bool lossless = !scene.polygons.empty();
    for (const Polygon& p : scene.polygons) lossless &= scene.material_of(p).reflectance[c] >= 1.0;
    if (lossless) names.push_back(c == 0 ? "red" : c == 1 ? "green" : "blue");
  }
  std::string list;
  for (size_t k = 0; k < names.size(); ++k) {
    list += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + names[k];
  }
  return list;
}

}  // namespace

void require_finite_solution(const Scene& scene, const SolveSettings& settings,
                             const PolygonBvh* bvh) {
  const std::string channels = lossless_channels(scene);
  if (channels.empty()) return;
  // One element per polygon, analytic F: from a point, whole polygons that close around it sum
  // to 1 up to rounding, however coarse the elements.
  const Mesh mesh = build_mesh(scene, default_max_edge(scene) / kDefaultMaxEdgeFraction);
  if (mesh.elements.size() > kMaxClosednessElements) return;
  std::unique_ptr<ElementVisibility> visibility;
  if (bvh) visibility = std::make_unique<ElementVisibility>(mesh, *bvh, settings.visibility_rays);
  const RadiosityProblem problem(scene, mesh, FormFactorSettings{}, visibility.get());
  std::vector<double> kept(problem.size());  // A_i kappa_i
  parallel_for(problem.size(), settings.threads, 16, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      double kappa = 0.0;
      for (size_t j = 0; j < problem.size(); ++j) {
        if (j != i) kappa += problem.coupling(i, j);
      }
      kept[i] = problem.area[i] * kappa;
    }
  });
  double escape = 0.0, area = 0.0;
  for (size_t i = 0; i < problem.size(); ++i) {
    escape += problem.area[i] - kept[i];
    area += problem.area[i];
  }
  if (escape > AMBIENT_MIN_ESCAPE * area) return;
  throw InputError(scene.source, std::string("no finite solution: reflectance 1 in a closed scene "
                                             "(every surface reflects all ") +
                                     channels +
                                     " light and none leaves the scene); make a reflectance "
                                     "less than 1 or open the scene");
}

}  // namespace radiosity
