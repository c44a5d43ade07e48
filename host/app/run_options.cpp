// RunOptions: everything one `radiosity` run was asked for, from flags and the scene file.
#include "app/run_options.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "output/image_format.h"
#include "scene/input_error.h"

namespace radiosity {

namespace {

using nlohmann::json;

// Applies one solver setting (the scene file's "solver" key or the flag of the same name).
void apply_setting(const std::string& key, const json& value, const std::string& where,
                   RunOptions& options) {
  const auto shown = [&]() {
    if (!value.is_number()) return value.dump();
    std::ostringstream number;
    number << value.get<double>();
    return number.str();
  };
  const auto text = [&]() {
    if (!value.is_string()) throw InputError(where, "must be a string");
    return value.get<std::string>();
  };
  const auto integer = [&](long long low, long long high) {
    if (!value.is_number_integer() || value.get<long long>() < low ||
        value.get<long long>() > high) {
      throw InputError(where, "must be a whole number from " + std::to_string(low) + " to " +
                                  std::to_string(high) + ", got " + shown());
    }
    return value.get<int>();
  };
  const auto positive = [&]() {
    if (!value.is_number() || !(value.get<double>() > 0.0) || !std::isfinite(value.get<double>())) {
      throw InputError(where, "must be a positive number, got " + shown());
    }
    return value.get<double>();
  };
  SolveSettings& s = options.solve;
  if (key == "method") {
    if (!parse_method(text(), &s.method)) {
      throw InputError(where, "unknown method '" + text() +
                                  "' (jacobi, gauss-seidel, progressive, direct, hierarchical)");
    }
  } else if (key == "backend") {
    if (!parse_backend(text(), &s.backend)) {
      throw InputError(where, "unknown backend '" + text() + "' (cpu, opencl)");
    }
  } else if (key == "form_factor") {
    if (!parse_form_factor_kind(text(), &s.form_factor.kind)) {
      throw InputError(where, "unknown form factor '" + text() + "' (point, disk, analytic)");
    }
  } else if (key == "visibility_rays") {
    s.visibility_rays = integer(0, kMaxVisibilityRays);
  } else if (key == "receiver_samples") {
    s.form_factor.receiver_samples = integer(1, 16);
  } else if (key == "max_iterations") {
    s.max_iterations = integer(0, 1'000'000'000);
  } else if (key == "max_edge") {
    options.max_edge = positive();
  } else if (key == "tolerance") {
    s.tolerance = positive();
  } else if (key == "eps") {
    s.hierarchical.eps = positive();
  } else if (key == "min_area") {
    s.hierarchical.min_area = positive();
  } else if (key == "max_depth") {
    s.hierarchical.max_depth = integer(0, kMaxDepthLimit);
  } else if (key == "shadow_eps") {
    if (!value.is_number() || !(value.get<double>() >= 0.0 && value.get<double>() <= 1.0)) {
      throw InputError(where, "must be a number from 0 to 1, got " + shown());
    }
    s.hierarchical.shadow_eps = value.get<double>();
  }
}

std::string flag_of(const std::string& key) {
  std::string flag = "--" + key;
  for (char& c : flag) c = c == '_' ? '-' : c;
  return flag;
}

glm::dvec3 parse_vector(const std::string& flag, const std::string& text) {
  std::istringstream in(text);
  glm::dvec3 v;
  char comma1 = 0, comma2 = 0;
  if (!(in >> v.x >> comma1 >> v.y >> comma2 >> v.z) || comma1 != ',' || comma2 != ',' ||
      !(in >> std::ws).eof() || !std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
    throw InputError(flag, "expects three numbers as x,y,z, got '" + text + "'");
  }
  return v;
}

}  // namespace

CommandLine::CommandLine()
    : app_("radiosity: diffuse global illumination by the radiosity method") {
  app_.set_version_flag("--version", std::string("radiosity ") + RADIOSITY_VERSION);
  app_.add_option("scene", scene_path_, "Scene file: .obj (with its .mtl) or .json");
  app_.add_option("--method", method_,
                  "jacobi (default), gauss-seidel, progressive, direct (dense LU, small scenes "
                  "only) or hierarchical (HSA91 quadtrees and links)");
  app_.add_option("--backend", backend_,
                  "cpu (default: double precision, every core) or opencl (float, any OpenCL "
                  "1.2 device; jacobi, progressive and hierarchical; gauss-seidel and direct "
                  "are CPU methods)");
  app_.add_option("--device", device_,
                  "OpenCL device: index from --list-devices or part of its name (default: "
                  "$RADIOSITY_DEVICE, else the first GPU, else the first device)");
  app_.add_flag("--list-devices", list_devices_, "list the OpenCL devices and exit");
  app_.add_flag("--profile", profile_, "print device time per kernel (OpenCL backend)");
  app_.add_option("--form-factor", form_factor_,
                  "analytic (default, point-to-polygon), disk or point");
  app_.add_option("--receiver-samples", receiver_samples_,
                  "N: evaluate form factors at N x N points of each receiver (default 1)");
  app_.add_option("--visibility-rays", visibility_rays_,
                  "rays per element pair for occlusion (default 16; 0: no occlusion test)");
  app_.add_option("--max-edge", max_edge_,
                  "longest element edge (default: 1/20 of the scene's bounding-box diagonal; "
                  "hierarchical refines the input polygons instead)");
  app_.add_option("--eps", eps_,
                  "hierarchical: refine links carrying more than this fraction of the radiated "
                  "power sum(A B) (default 2e-5)");
  app_.add_option("--min-area", min_area_,
                  "hierarchical: smallest element as a fraction of the total area (default 1e-5)");
  app_.add_option("--max-depth", max_depth_,
                  "hierarchical: levels below each input polygon (default 9)");
  app_.add_option("--shadow-eps", shadow_eps_,
                  "hierarchical: partly occluded links refine down to this fraction of --eps "
                  "(default 1/16; 0: down to --min-area and --max-depth)");
  app_.add_option("--links-of", links_of_,
                  "hierarchical: draw the links leaf N (its row in --elements) gathers through, "
                  "green where fully visible, red to yellow where partly (thesis fig. 3.10)");
  app_.add_option("--tolerance", tolerance_,
                  "stop when unconverged power / emitted power falls below this (default 1e-4)");
  app_.add_option("--max-iterations", max_iterations_,
                  "cap on sweeps (default 1000), progressive shots (default 100 per element) or "
                  "hierarchical iterations (default 100); the defaults grow for bright scenes, "
                  "to 2 ln(1/tolerance) / (1 - the largest reflectance); a solve stopped by its "
                  "cap exits with code 3");
  app_.add_option("--threads", threads_, "worker threads (default: all)");
  app_.add_option("--image", images_, "image file(s): .exr (linear radiance) or .png (sRGB)");
  app_.add_option("--export", exports_,
                  "mesh file(s) with per-vertex radiosity: .glb (glTF 2.0: COLOR_0 tone-mapped as "
                  "the PNG, _RADIANCE linear B/pi, unlit; for viewer/) or .ply (sRGB vertex "
                  "colours; MeshLab, Blender)");
  app_.add_option("--image-every-iteration", iteration_images_,
                  "DIR: a PNG per iteration, DIR/iteration-0001.png on (thesis fig. 7.1), all at "
                  "the final image's exposure; needs a camera; not for --method direct");
  app_.add_option("--width", width_, "image width in pixels (default 512)");
  app_.add_option("--height", height_, "image height in pixels (default 512)");
  app_.add_option("--eye", eye_, "camera position x,y,z (overrides the scene's camera)");
  app_.add_option("--target", target_, "point the camera looks at, x,y,z");
  app_.add_option("--up", up_, "camera up direction x,y,z (default 0,1,0)");
  app_.add_option("--fov", fov_, "vertical field of view in degrees (default 45)");
  app_.add_flag("--flat", flat_, "flat shading: one colour per element (default: Gouraud)");
  app_.add_flag("--wireframe", wireframe_, "draw the element edges over the image");
  app_.add_option("--exposure", exposure_, "PNG exposure in stops over the automatic one");
  app_.add_option("--supersample", supersample_, "samples per pixel along each axis (default 3)");
  app_.add_option("--report", report_, "write a JSON report of the run");
  app_.add_option("--elements", elements_, "write a CSV of the elements: surface,x,y,z,area,r,g,b");
  app_.add_flag("--quiet", quiet_, "no progress line and no summary");
  app_.add_flag("--strict", strict_,
                "refuse the scene where the loader would take a default and warn (a face "
                "without a material, a zero-area or concave face, a missing .mtl, ...): exit "
                "code 2 naming the file and line; also \"strict\": true in a JSON scene");
}

void CommandLine::check_outputs() const {
  std::vector<std::string> outputs = images_;
  outputs.insert(outputs.end(), exports_.begin(), exports_.end());
  if (!report_.empty()) outputs.push_back(report_);
  if (!elements_.empty()) outputs.push_back(elements_);
  for (const std::string& path : outputs) {
    if (std::filesystem::is_directory(path)) {
      throw InputError(path, "is a folder; give the path of a file to write");
    }
  }
  if (!RADIOSITY_HAVE_IMAGES && !images_.empty()) {
    throw InputError("--image",
                     "this build has no image output: OpenImageIO was not found when "
                     "it was built (install libopenimageio-dev and rebuild)");
  }
  for (const std::string& image : images_) {
    if (!is_image_path(image)) {
      throw InputError("--image", "'" + image + "' must end in .exr or .png");
    }
  }
  for (const std::string& path : exports_) {
    if (!is_export_path(path)) {
      throw InputError("--export", "'" + path + "' must end in .glb or .ply");
    }
  }
  if (!iteration_images_.empty()) {
    if (!RADIOSITY_HAVE_IMAGES) {
      throw InputError("--image-every-iteration",
                       "this build has no image output: OpenImageIO was not found when it was "
                       "built (install libopenimageio-dev and rebuild)");
    }
    if (std::filesystem::exists(iteration_images_) &&
        !std::filesystem::is_directory(iteration_images_)) {
      throw InputError(iteration_images_, "is not a folder (--image-every-iteration DIR)");
    }
  }
  if (!images_.empty() && (width_ < 0 || height_ < 0 || width_ > 16384 || height_ > 16384)) {
    throw InputError("--width/--height", "must be from 1 to 16384 pixels");
  }
  if (app_.count("--width") && width_ < 1) throw InputError("--width", "must be at least 1");
  if (app_.count("--height") && height_ < 1) throw InputError("--height", "must be at least 1");
  if (supersample_ < 1 || supersample_ > 8) throw InputError("--supersample", "must be 1 to 8");
  if (app_.count("--threads") && (threads_ < 1 || threads_ > 4096)) {
    throw InputError("--threads", "must be from 1 to 4096");
  }
  if (!std::isfinite(exposure_)) throw InputError("--exposure", "must be a finite number");
}

RunOptions CommandLine::resolve(const LoadedScene& loaded) const {
  RunOptions options;
  options.scene_path = scene_path_;
  for (const auto& item : loaded.solver.items()) {
    apply_setting(item.key(), item.value(),
                  loaded.solver_where.at(item.key()) + ": solver." + item.key(), options);
  }
  const std::vector<std::pair<std::string, json>> flags = {{"method", method_},
                                                           {"backend", backend_},
                                                           {"form_factor", form_factor_},
                                                           {"visibility_rays", visibility_rays_},
                                                           {"receiver_samples", receiver_samples_},
                                                           {"max_edge", max_edge_},
                                                           {"tolerance", tolerance_},
                                                           {"max_iterations", max_iterations_},
                                                           {"eps", eps_},
                                                           {"min_area", min_area_},
                                                           {"max_depth", max_depth_},
                                                           {"shadow_eps", shadow_eps_}};
  for (const auto& [key, value] : flags) {
    if (app_.count(flag_of(key))) apply_setting(key, value, flag_of(key), options);
  }
  options.solve.threads = threads_;
  if (app_.count("--links-of")) {
    if (options.solve.method != Method::hierarchical || images_.empty() || links_of_ < 0) {
      throw InputError("--links-of",
                       "draws a leaf's links into --image: it needs --method "
                       "hierarchical, an --image and a leaf number >= 0");
    }
    options.solve.hierarchical.links_of = links_of_;
  }
  options.solve.device = device_;
  if (options.solve.backend == Backend::opencl &&
      (options.solve.method == Method::gauss_seidel || options.solve.method == Method::direct)) {
    throw InputError("--method", std::string(to_string(options.solve.method)) +
                                     " is a CPU method; use jacobi or progressive with "
                                     "--backend opencl");
  }
  if (!iteration_images_.empty() && options.solve.method == Method::direct) {
    throw InputError("--image-every-iteration",
                     "the direct method has no iterations to draw (jacobi, gauss-seidel, "
                     "progressive and hierarchical have)");
  }
  if (app_.count("--device") && options.solve.backend != Backend::opencl) {
    throw InputError("--device", "selects an OpenCL device: add --backend opencl");
  }

  const Scene& scene = loaded.scene;
  options.width = app_.count("--width") ? width_ : scene.image_width.value_or(512);
  options.height = app_.count("--height") ? height_ : scene.image_height.value_or(512);
  options.camera = scene.camera;
  if (app_.count("--eye") || app_.count("--target")) {
    if (!options.camera && !(app_.count("--eye") && app_.count("--target"))) {
      throw InputError("--eye/--target", "the scene has no camera: give both --eye and --target");
    }
    if (!options.camera) options.camera = Camera{};
    if (app_.count("--eye")) options.camera->eye = parse_vector("--eye", eye_);
    if (app_.count("--target")) options.camera->target = parse_vector("--target", target_);
  }
  if (options.camera) {
    if (app_.count("--up")) options.camera->up = parse_vector("--up", up_);
    if (app_.count("--fov")) {
      if (!(fov_ > 0.0 && fov_ < 180.0)) throw InputError("--fov", "must lie between 0 and 180");
      options.camera->fov_deg = fov_;
    }
    const glm::dvec3 forward = options.camera->target - options.camera->eye;
    const glm::dvec3& up = options.camera->up;
    const glm::dvec3 side(forward.y * up.z - forward.z * up.y, forward.z * up.x - forward.x * up.z,
                          forward.x * up.y - forward.y * up.x);
    if (side == glm::dvec3(0.0)) {
      throw InputError("--eye/--target/--up", "the view direction is zero or parallel to up");
    }
  }
  if ((!images_.empty() || !iteration_images_.empty()) && !options.camera) {
    throw InputError(scene_path_,
                     "an image needs a camera: the scene has none, give --eye and "
                     "--target (or use a JSON scene with \"camera\")");
  }
  options.images = images_;
  options.exports = exports_;
  options.iteration_images_dir = iteration_images_;
  options.report_path = report_;
  options.elements_path = elements_;
  options.flat = flat_;
  options.wireframe = wireframe_;
  options.exposure_stops = exposure_;
  options.supersample = supersample_;
  options.quiet = quiet_;
  options.profile = profile_;
  return options;
}

}  // namespace radiosity
