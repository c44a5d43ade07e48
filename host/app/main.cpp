// The `radiosity` command: load a scene, mesh it, solve, write images, elements and a report.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "app/iteration_frames.h"
#include "app/run_options.h"
#include "app/serve_command.h"
#include "app/settings_table.h"
#include "app/status_line.h"
#include "cl/device.h"
#include "cl/runtime.h"
#include "image_io/image_codec.h"
#include "mesh/mesh.h"
#include "output/exported_mesh.h"
#include "output/gltf_file.h"
#include "output/image_file.h"
#include "output/output_file.h"
#include "output/ply_file.h"
#include "output/render.h"
#include "output/tables.h"
#include "solve/coplanar_overlap.h"
#include "solve/cpu/cpu_info.h"
#include "solve/solver.h"
#include "util/byte_format.h"
#include "util/clock.h"
#include "util/input_error.h"
#include "util/numbers.h"
#include "util/parallel_for.h"
#include "util/program_main.h"

namespace radiosity {
namespace {

// The exit code of a solve that is not converged (stopped by its iteration cap, or its B NaN,
// infinite or negative): the outputs are written (the estimate so far), and a script can tell.
constexpr int kExitNotConverged = 3;

void make_parent_directory(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code error;
  if (!parent.empty()) std::filesystem::create_directories(parent, error);
  if (error) throw std::runtime_error(path + ": cannot create directory: " + error.message());
}

// The settings come from settings_table(); `options.max_edge` is the one the mesh was built
// with, unset for hierarchical radiosity, which makes its elements by refinement.
nlohmann::json report_of(const RunOptions& options, const Mesh& mesh, const Solution& solution,
                         const std::string& device, size_t surfaces) {
  nlohmann::json skipped = nlohmann::json::array();
  for (const SkippedEffect& s : solution.skipped) {
    skipped.push_back({{"effect", s.effect}, {"reason", s.reason}});
  }
  double radiated = 0.0;
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const glm::dvec3& b = solution.radiosity[i];
    radiated += mesh.elements[i].area * (b.x + b.y + b.z);
  }
  nlohmann::json report = {{"version", RADIOSITY_VERSION},
                           {"scene", options.scene_path},
                           {"device", device},
                           {"threads", thread_count(options.solve.threads)},
                           {"surfaces", surfaces},
                           {"elements", mesh.elements.size()},
                           {"links", solution.links},
                           {"iterations", solution.iterations},
                           {"converged", solution.converged},
                           {"not_converged_reason", solution.not_converged_reason},
                           {"residual", solution.residual},
                           {"radiated_power", radiated},
                           {"timings_s", solution.timings_s},
                           {"skipped", skipped}};
  report_settings(options, report);
  return report;
}

// What hierarchical radiosity adds to the report: its tree and each iteration.
void add_hierarchy_report(nlohmann::json& report, const HierarchyStats& stats) {
  report["nodes"] = stats.nodes;
  report["leaves"] = stats.leaves;
  report["depth"] = stats.depth;
  report["initial_links"] = stats.initial_links;
  report["clusters"] = stats.clusters;
  report["cluster_links"] = stats.cluster_links;
  report["cluster_pair_links"] = stats.cluster_pair_links;
  report["faint_links"] = stats.faint_links;
  report["setup_bytes"] = stats.setup_bytes;
  report["result_bytes"] = stats.result_bytes;
  report["capacity_growths"] = stats.capacity_growths;
  nlohmann::json iterations = nlohmann::json::array();
  for (const IterationStats& it : stats.iterations) {
    iterations.push_back({{"links_added", it.links_added},
                          {"links", it.links},
                          {"leaves", it.leaves},
                          {"refine_rounds", it.refine_rounds},
                          {"residual", it.residual},
                          {"transfer_bytes", it.transfer_bytes},
                          {"seconds",
                           {{"refine", it.refine_s},
                            {"form_factors", it.form_factors_s},
                            {"visibility", it.visibility_s},
                            {"gather", it.gather_s},
                            {"push_pull", it.push_pull_s}}}});
  }
  report["per_iteration"] = iterations;
}

// Links as lines twice as bright as the mean element, so they stand out without darkening the
// automatic exposure: green where fully visible, red (nearly hidden) to yellow (nearly visible)
// where partly.
std::vector<ColoredSegment> link_lines(const std::vector<LinkSegment>& links,
                                       const std::vector<glm::dvec3>& radiosity) {
  double mean = 0.0;
  for (const glm::dvec3& b : radiosity) mean += std::max({b.x, b.y, b.z}) / radiosity.size();
  const double radiance = 2.0 * mean / kPi;
  std::vector<ColoredSegment> lines;
  for (const LinkSegment& link : links) {
    const glm::dvec3 colour =
        link.visibility >= 1.0 ? glm::dvec3(0.0, 1.0, 0.0) : glm::dvec3(1.0, link.visibility, 0.0);
    lines.push_back({link.receiver, link.sender, radiance * colour});
  }
  return lines;
}

// The per-kernel table of --profile: launches, device time, share of the total.
void print_profile(KernelProfiler& profiler) {
  const double total = profiler.total_seconds();
  std::fprintf(stderr, "%-20s %10s %12s %7s\n", "kernel", "launches", "device ms", "share");
  for (const auto& [name, t] : profiler.totals()) {
    std::fprintf(stderr, "%-20s %10lld %12.3f %6.1f%%\n", name.c_str(), t.launches, t.seconds * 1e3,
                 total > 0.0 ? 100.0 * t.seconds / total : 0.0);
  }
}

int run(int argc, char** argv) {
  const auto start = Clock::now();
  CommandLine command_line;
  try {
    command_line.app().parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return command_line.app().exit(e);  // --help, --version
    std::fprintf(stderr, "error: %s (see radiosity --help)\n", e.what());
    return 2;
  }
  if (command_line.list_devices()) {
    const std::vector<DeviceEntry> devices = list_devices();
    if (devices.empty()) std::printf("no OpenCL device found (is an OpenCL driver installed?)\n");
    for (const DeviceEntry& d : devices) {
      std::printf("%d: %s, %u compute units, %s\n", d.index, d.description().c_str(),
                  d.compute_units, format_bytes(static_cast<double>(d.global_memory)).c_str());
    }
    return 0;
  }
  if (command_line.scene_path().empty()) {
    throw InputError("radiosity",
                     "no scene file given (radiosity SCENE [options], or radiosity "
                     "serve SCENE; see --help)");
  }
  command_line.check_outputs();
  const auto load_start = Clock::now();
  const LoadedScene loaded = load_scene(command_line.scene_path(), {command_line.strict()});
  RunOptions options = command_line.resolve(loaded);
  const Scene& scene = loaded.scene;
  const double load_seconds = seconds_since(load_start);

  for (const std::string& warning : loaded.warnings) {
    std::fprintf(stderr, "warning: %s\n", warning.c_str());
  }
  if (const std::optional<std::string> overlap = coplanar_overlap_warning(scene)) {
    std::fprintf(stderr, "warning: %s\n", overlap->c_str());
  }
  std::unique_ptr<ClRuntime> runtime;
  std::string device;
  double open_device_seconds = 0.0;
  if (options.solve.backend == Backend::opencl) {
    const auto open_start = Clock::now();
    runtime = std::make_unique<ClRuntime>(choose_device(options.solve.device));
    open_device_seconds = seconds_since(open_start);
    device = runtime->device().description();
  } else {
    device =
        cpu_model_name() + ", " + std::to_string(thread_count(options.solve.threads)) + " threads";
  }
  if (!options.quiet) std::fprintf(stderr, "device: %s\n", device.c_str());
#if RADIOSITY_HAVE_SERVE
  if (options.serve) return serve_scene(options, scene, runtime.get());
#endif

  StatusLine status(!options.quiet && isatty(STDERR_FILENO));
  options.solve.progress = [&status](const std::string& line) { status.show(line); };
  std::optional<IterationFrames> frames;
  if (!options.iteration_images_dir.empty()) {
    frames.emplace(options.iteration_images_dir);
    options.solve.on_iteration = [&frames](const Mesh& elements,
                                           const std::vector<glm::dvec3>& radiosity) {
      frames->record(elements, radiosity);
    };
  }

  Mesh mesh;
  Solution solution;
  std::optional<HierarchyStats> hierarchy;
  std::vector<LinkSegment> links_of_leaf;
  if (options.solve.method == Method::hierarchical) {
    HierarchicalResult result = solve_hierarchical(scene, options.solve, runtime.get());
    mesh = std::move(result.leaves);
    solution = std::move(result.solution);
    hierarchy = std::move(result.stats);
    links_of_leaf = std::move(result.links_of_leaf);
    options.max_edge.reset();  // the input polygons were refined, not meshed
    const int leaf = options.solve.hierarchical.links_of;
    if (leaf >= static_cast<int>(mesh.elements.size())) {
      std::fprintf(stderr, "warning: --links-of %d: there are only %zu leaves; no links drawn\n",
                   leaf, mesh.elements.size());
    }
  } else {
    const auto mesh_start = Clock::now();
    options.max_edge = options.max_edge.value_or(default_max_edge(scene));
    mesh = build_mesh(scene, *options.max_edge);
    const double mesh_seconds = seconds_since(mesh_start);
    solution = solve(scene, mesh, options.solve, runtime.get());
    solution.timings_s["mesh"] = mesh_seconds;
  }
  status.clear();
  if (!options.quiet) {
    for (const SkippedEffect& s : solution.skipped) {
      std::fprintf(stderr, "skipped %s: %s\n", s.effect.c_str(), s.reason.c_str());
    }
  }
  const bool interreflection_skipped =
      std::any_of(solution.skipped.begin(), solution.skipped.end(),
                  [](const SkippedEffect& s) { return s.effect == "interreflection"; });
  if (solution.links == 0 && !interreflection_skipped) {
    std::fprintf(stderr,
                 "warning: %s: no light travels between surfaces: no two of the %zu elements "
                 "face each other, so every B is its E\n",
                 scene.source.c_str(), mesh.elements.size());
  }
  nlohmann::json kernels = nlohmann::json::object();
  if (runtime) {
    for (const auto& [name, total] : runtime->profiler().totals()) {
      kernels[name] = {{"launches", total.launches}, {"seconds", total.seconds}};
    }
    if (options.profile) print_profile(runtime->profiler());
  }
  solution.timings_s["load"] = load_seconds;
  // What a one-off run pays before any work and a served session once: the image module, the
  // platform, context and queue, and every method's program builds (or loads from the cache).
  if (const double seconds = image_codec_load_seconds(); seconds > 0.0) {
    solution.timings_s["image_module"] = seconds;
  }
  if (runtime) {
    solution.timings_s["open_device"] = open_device_seconds;
    const auto& host_totals = runtime->host_totals();
    const auto builds = host_totals.find(ClRuntime::kBuildPrograms);
    solution.timings_s["programs"] = builds == host_totals.end() ? 0.0 : builds->second.seconds;
  }

  // Every output is written to a temporary first and renamed into place only when all of them
  // were written, so a failure leaves none behind (output/output_file.h).
  const auto output_start = Clock::now();
  std::vector<std::unique_ptr<OutputFile>> outputs;
  const auto stage = [&outputs](const std::string& path) -> OutputFile& {
    make_parent_directory(path);
    outputs.push_back(std::make_unique<OutputFile>(path));
    return *outputs.back();
  };
  if (!options.elements_path.empty()) {
    write_elements_csv(stage(options.elements_path), mesh, solution);
  }
  const ExportedMesh exported =
      options.exports.empty() ? ExportedMesh{}
                              : exported_mesh(mesh, solution.radiosity, options.exposure_stops);
  for (const std::string& path : options.exports) {
    if (export_format_of(path) == ExportFormat::kGlb) {
      write_glb(stage(path), exported, options.camera,
                static_cast<double>(options.width) / options.height);
    } else {
      write_ply(stage(path), exported);
    }
  }
  RenderOptions render_options;
  double png_scale = 1.0;
  if (!options.images.empty() || frames) {
    render_options.width = options.width;
    render_options.height = options.height;
    render_options.camera = *options.camera;
    render_options.flat = options.flat;
    render_options.wireframe = options.wireframe;
    render_options.supersample = options.supersample;
    // The links are drawn over the final picture only.
    RenderOptions final_options = render_options;
    final_options.segments = link_lines(links_of_leaf, solution.radiosity);
    const Image image = render(mesh, solution.radiosity, final_options);
#if RADIOSITY_HAVE_IMAGES
    png_scale = image_exposure_scale(image, options.exposure_stops);
    for (const std::string& path : options.images) {
      write_image_to(stage(path), image, options.exposure_stops);
    }
#endif
  }
  solution.timings_s["output"] = seconds_since(output_start);
  solution.timings_s["total"] = seconds_since(start);
  if (!options.report_path.empty()) {
    nlohmann::json report = report_of(options, mesh, solution, device, scene.polygons.size());
    if (runtime) report["kernels"] = kernels;
    if (hierarchy) add_hierarchy_report(report, *hierarchy);
    write_report(stage(options.report_path), report);
  }
  commit_outputs(outputs);
  // One at a time after the others, each complete or absent, so that a long series holds no
  // more than one file open.
  if (frames) {
    const std::vector<std::string> written = frames->write(render_options, png_scale);
    if (!options.quiet) {
      std::fprintf(stderr, "%zu iteration pictures in %s\n", written.size(),
                   options.iteration_images_dir.c_str());
    }
  }
  // The summary stays out of an output written to standard output.
  const bool output_on_stdout = std::any_of(outputs.begin(), outputs.end(), [](const auto& file) {
    return file->writes_standard_output();
  });
  if (!options.quiet) {
    std::fprintf(output_on_stdout ? stderr : stdout,
                 "%s: %s, %zu elements, %lld links, %d iterations, %s (residual %.2e), %.2f s\n",
                 scene.source.c_str(), to_string(options.solve.method), mesh.elements.size(),
                 solution.links, solution.iterations,
                 solution.converged ? "converged" : "NOT converged", solution.residual,
                 solution.timings_s["total"]);
  }
  if (!solution.converged) {
    std::fprintf(stderr, "warning: %s: not converged: %s (exit code %d)\n", scene.source.c_str(),
                 solution.not_converged_reason.c_str(), kExitNotConverged);
    return kExitNotConverged;
  }
  return 0;
}

}  // namespace
}  // namespace radiosity

int main(int argc, char** argv) {
  return radiosity::run_main(radiosity::run, argc, argv,
                             "; try a larger --max-edge (hierarchical: a larger --eps or "
                             "--min-area)");
}
