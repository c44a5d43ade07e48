// RunOptions: everything one `radiosity` run was asked for, from flags and the scene file.
#include "app/run_options.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "app/help_text.h"
#include "app/settings_table.h"
#include "image_io/image_codec.h"
#include "output/image_format.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

using nlohmann::json;

// The JSON value of a setting's flag, of the type its row asks for.
json flag_value(const Setting& setting, const std::string& name, int whole, double number) {
  switch (setting.type) {
    case SettingType::name:
      return name;
    case SettingType::whole:
      return whole;
    case SettingType::positive:
    case SettingType::fraction:
      break;
  }
  return number;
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
    : app_(
          "radiosity: diffuse global illumination by the radiosity method.\n"
          "Reads a scene (.obj with its .mtl, or a .json naming OBJ files), meshes it, solves "
          "for the\nradiosity of every element and writes images, an element table and a "
          "report.",
          "radiosity"),
      setting_flags_(settings_table().size()) {
  app_.set_version_flag("--version", version_line());
  app_.formatter(help_formatter());
  app_.footer(help_footer());
  app_.add_option("scene", scene_path_, "Scene file: .obj (with its .mtl) or .json");
  // The solver's flags belong to the main command; fallthrough lets them follow `serve SCENE`.
  serve_ = app_.add_subcommand(
      "serve", wrapped_help("live mode: radiosity serve SCENE solves SCENE, keeps the solve "
                            "resident and serves the viewer, where lights and materials can be "
                            "changed (radiosity serve --help)"));
  serve_->footer(
      "\nThe page changes lights' colour, intensity and switch and materials' reflectance and is\n"
      "sent the new radiosity as it converges, from the links kept (hierarchical unless --method\n"
      "says otherwise; on --backend opencl from a new hierarchy, with its programs kept). The\n"
      "solver flags of radiosity --help apply.\n"
      "\nExample:\n"
      "  radiosity serve scenes/cornell-box.json --port 8080\n"
      "      then open http://127.0.0.1:8080/ (npm ci --prefix viewer first, for three.js)\n");
  serve_->fallthrough();
  serve_->formatter(help_formatter());
  serve_->add_option("scene", scene_path_, "Scene file: .obj (with its .mtl) or .json");
  serve_->add_option("--port", serve_options_.port,
                     wrapped_help("TCP port, 0 for any free one (default " +
                                  std::to_string(kDefaultServePort) + ")"));
  serve_->add_option("--host", serve_options_.host,
                     wrapped_help(std::string("address to listen on (default ") +
                                  kDefaultServeHost +
                                  ": this machine only; 0.0.0.0 takes requests from any host)"));
  serve_->add_option("--viewer-dir", serve_options_.viewer_dir,
                     wrapped_help("the viewer's folder, with node_modules/three (default: the "
                                  "installed share/radiosity/viewer, else the source tree's "
                                  "viewer/)"));

  const std::vector<Setting>& settings = settings_table();
  for (size_t i = 0; i < settings.size(); ++i) {
    const Setting& setting = settings[i];
    const std::string help = setting_help(setting);
    SettingFlag& flag = setting_flags_[i];
    CLI::Option* option =
        setting.type == SettingType::name    ? app_.add_option(flag_of(setting), flag.name, help)
        : setting.type == SettingType::whole ? app_.add_option(flag_of(setting), flag.whole, help)
                                             : app_.add_option(flag_of(setting), flag.number, help);
    option->group(setting.group);
  }
  app_.add_option("--threads", threads_, wrapped_help("worker threads (default: all)"))
      ->group(kSolverGroup);
  app_.add_option("--links-of", links_of_,
                  wrapped_help("draw the links leaf N (its row in --elements) gathers through, "
                               "green where fully visible, red to yellow where partly (thesis "
                               "fig. 3.10); needs --image"))
      ->group(kHierarchicalGroup);

  app_.add_option("--device", device_,
                  wrapped_help("OpenCL device: index from --list-devices or part of its name "
                               "(default: $RADIOSITY_DEVICE, else the first GPU, else the first "
                               "device)"))
      ->group(kOpenClGroup);
  app_.add_flag("--list-devices", list_devices_, "list the OpenCL devices and exit")
      ->group(kOpenClGroup);
  app_.add_flag("--profile", profile_, "print device time per kernel")->group(kOpenClGroup);

  app_.add_option("--report", report_, "write a JSON report of the run")->group(kOutputGroup);
  app_.add_option("--elements", elements_,
                  wrapped_help("write a CSV of the elements: surface,x,y,z,area,r,g,b"))
      ->group(kOutputGroup);
  app_.add_flag("--quiet", quiet_, "no progress line and no summary")->group(kOutputGroup);
  app_.add_option("--export", exports_,
                  wrapped_help("mesh file(s) with per-vertex radiosity: .glb (glTF 2.0: COLOR_0 "
                               "tone-mapped as the PNG, _RADIANCE linear B/pi, unlit; for "
                               "viewer/) or .ply (sRGB vertex colours; MeshLab, Blender)"))
      ->group(kOutputGroup);
  app_.add_flag("--strict", strict_,
                wrapped_help("refuse the scene where the loader would take a default and warn (a "
                             "face without a material, a zero-area or concave face, a missing "
                             ".mtl, ...): exit code 2 naming the file and line; also "
                             "\"strict\": true in a JSON scene"))
      ->group(kOutputGroup);

  app_.add_option("--image", images_,
                  wrapped_help("image file(s): .exr (linear radiance) or .png (sRGB)"))
      ->group(kImageGroup);
  app_.add_option("--width", width_, "image width in pixels (default 512)")->group(kImageGroup);
  app_.add_option("--height", height_, "image height in pixels (default 512)")->group(kImageGroup);
  app_.add_option("--eye", eye_, "camera position x,y,z (overrides the scene's camera)")
      ->group(kImageGroup);
  app_.add_option("--target", target_, "point the camera looks at, x,y,z")->group(kImageGroup);
  app_.add_option("--up", up_, "camera up direction x,y,z (default 0,1,0)")->group(kImageGroup);
  app_.add_option("--fov", fov_, "vertical field of view in degrees (default 45)")
      ->group(kImageGroup);
  app_.add_flag("--flat", flat_, "flat shading: one colour per element (default: Gouraud)")
      ->group(kImageGroup);
  app_.add_flag("--wireframe", wireframe_, "draw the element edges over the image")
      ->group(kImageGroup);
  app_.add_option("--exposure", exposure_, "PNG exposure in stops over the automatic one")
      ->group(kImageGroup);
  app_.add_option("--supersample", supersample_, "samples per pixel along each axis (default 3)")
      ->group(kImageGroup);
  app_.add_option("--image-every-iteration", iteration_images_,
                  wrapped_help("DIR: a PNG per iteration, DIR/iteration-0001.png on (thesis fig. "
                               "7.1), all at the final image's exposure; needs a camera; not for "
                               "--method direct"))
      ->group(kImageGroup);
}

void CommandLine::check_outputs() const {
  if (serves()) {
    if (!RADIOSITY_HAVE_SERVE) {
      throw InputError("radiosity serve",
                       "this build has no live mode: cpp-httplib was not found when it was built "
                       "(install libcpp-httplib-dev and rebuild)");
    }
    if (!images_.empty() || !exports_.empty() || !report_.empty() || !elements_.empty() ||
        !iteration_images_.empty()) {
      throw InputError("radiosity serve", "writes no files: the page shows the solve");
    }
    if (serve_options_.port < 0 || serve_options_.port > 65535) {
      throw InputError("--port", "must be from 0 to 65535");
    }
  }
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
  // The image module loads now, not after the solve whose pictures it would write.
  if (RADIOSITY_HAVE_IMAGES && (!images_.empty() || !iteration_images_.empty())) {
    try {
      image_codec();
    } catch (const std::runtime_error& e) {
      throw InputError(images_.empty() ? "--image-every-iteration" : "--image", e.what());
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
  // Live mode keeps a hierarchy; a scene's or a flag's method still goes over it.
  if (serves()) {
    options.serve = serve_options_;
    options.solve.method = Method::hierarchical;
  }
  // The scene file's settings first, then the flags over them.
  for (const auto& item : loaded.solver.items()) {
    if (find_setting(item.key())) continue;
    std::set<std::string> allowed;
    for (const Setting& row : settings_table()) allowed.insert(row.key);
    std::string list;
    for (const std::string& key : allowed) list += (list.empty() ? "" : ", ") + key;
    throw InputError(loaded.solver_where.at(item.key()),
                     "unknown key '" + item.key() + "' in 'solver' (allowed: " + list + ")");
  }
  for (const auto& item : loaded.solver.items()) {
    apply_setting(*find_setting(item.key()), item.value(),
                  loaded.solver_where.at(item.key()) + ": solver." + item.key(), options);
  }
  const std::vector<Setting>& settings = settings_table();
  for (size_t i = 0; i < settings.size(); ++i) {
    const std::string flag = flag_of(settings[i]);
    if (!app_.count(flag)) continue;
    const SettingFlag& given = setting_flags_[i];
    apply_setting(settings[i], flag_value(settings[i], given.name, given.whole, given.number), flag,
                  options);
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
