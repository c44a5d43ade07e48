// live_benchmark: radiosity serve's relight, timed from the request to the update's arrival,
// beside the solve inside it. A live session of the scene is served on a free port of
// 127.0.0.1 in this process; an HTTP client alternates the first light between its intensity
// and twice it, and reads each streamed answer to its last line.
#include <httplib.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_output.h"
#include "cl/device.h"
#include "cl/runtime.h"
#include "live/live_server.h"
#include "live/live_session.h"
#include "scene/scene_file.h"
#include "util/clock.h"
#include "util/input_error.h"
#include "util/program_main.h"

namespace radiosity {
namespace {

using nlohmann::json;

// The first material that emits, by name.
std::string first_light(const json& scene, double& intensity) {
  for (const json& material : scene["materials"]) {
    if (material["light"]) {
      intensity = material["intensity"];
      return material["name"];
    }
  }
  throw InputError("live_benchmark", "the scene has no light to change");
}

int run(int argc, char** argv) {
  std::string scene_path = "scenes/cornell-box.json", backend = "cpu", device, json_path;
  int repeats = 10, threads = 0;
  double eps = kDefaultRefineEpsilon;
  double min_area = HierarchicalSettings().min_area;
  int max_depth = HierarchicalSettings().max_depth;
  CLI::App app("live_benchmark: radiosity serve's relight, request to update, and its solve");
  app.add_option("--scene", scene_path, "scene file (default scenes/cornell-box.json)");
  app.add_option("--backend", backend, "cpu or opencl (default cpu)")
      ->check(CLI::IsMember({"cpu", "opencl"}));
  app.add_option("--device", device, "OpenCL device (index or name part)");
  app.add_option("--eps", eps, "the hierarchy's refinement threshold");
  app.add_option("--min-area", min_area, "the least leaf area, a fraction of the scene's");
  app.add_option("--max-depth", max_depth, "the most levels below a root");
  app.add_option("--repeats", repeats, "timed relights (median)")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "CPU threads (default: all)");
  app.add_option("--json", json_path, "write the result as JSON");
  CLI11_PARSE(app, argc, argv);

  SolveSettings settings;
  settings.method = Method::hierarchical;
  settings.hierarchical.eps = eps;
  settings.hierarchical.min_area = min_area;
  settings.hierarchical.max_depth = max_depth;
  settings.threads = threads;
  std::unique_ptr<ClRuntime> runtime;
  std::string solver = cpu_description(threads);
  if (backend == "opencl") {
    settings.backend = Backend::opencl;
    runtime = std::make_unique<ClRuntime>(choose_device(device));
    solver = runtime->device().description();
  }
  const auto setup_start = Clock::now();
  LiveSession session(load_scene(scene_path).scene, settings, runtime.get(), std::nullopt, 1.0);
  const double first_solve_s = seconds_since(setup_start);
  LiveServer server(session, RADIOSITY_SOURCE_VIEWER_DIR);
  const int port = server.bind(kDefaultServeHost, 0);
  std::thread serving([&server] { server.run(); });
  httplib::Client client(kDefaultServeHost, port);

  double intensity = 0.0;
  const std::string light = first_light(json::parse(client.Get("/live/scene")->body), intensity);
  std::vector<double> request_s, solve_s, update_s, device_s, iterations;
  json rows = json::array();
  // One untimed relight first, so that every timed one starts from a settled solution.
  for (int i = -1; i < repeats; ++i) {
    const double target = (i % 2 == 0 ? 2.0 : 1.0) * intensity;
    const std::string body = json{{"material", light}, {"intensity", target}}.dump();
    const auto start = Clock::now();
    const httplib::Result result = client.Post("/live/relight", body, "application/json");
    const double seconds = seconds_since(start);
    if (!result || result->status != 200) throw std::runtime_error("the relight failed");
    std::istringstream lines(result->body);
    std::string line, last;
    while (std::getline(lines, line)) last = line;
    const json done = json::parse(last);
    if (done["type"] != "done") throw std::runtime_error("the solve failed: " + last);
    if (i < 0) continue;
    request_s.push_back(seconds);
    solve_s.push_back(done["solve_s"]);
    update_s.push_back(done["update_s"]);
    const json& timings = done["timings_s"];
    if (timings.contains("device")) device_s.push_back(timings["device"]);
    iterations.push_back(done["iterations"]);
    rows.push_back({{"intensity", target},
                    {"request_s", seconds},
                    {"solve_s", done["solve_s"]},
                    {"update_s", done["update_s"]},
                    {"timings_s", timings},
                    {"iterations", done["iterations"]},
                    {"leaves", done["leaves"]},
                    {"mesh_changed", done["mesh_changed"]},
                    {"answer_bytes", result->body.size()}});
  }
  server.stop();
  serving.join();

  char on_device[48] = "";
  if (!device_s.empty()) {
    std::snprintf(on_device, sizeof on_device, " (%.2f ms on the device)", 1e3 * median(device_s));
  }
  std::printf(
      "%s: %s, %d relights: request to update %.1f ms, solve %.1f ms%s, update made in %.1f "
      "ms, %.0f iterations, %lld leaves (medians); first solve %.2f s\n",
      scene_path.c_str(), solver.c_str(), repeats, 1e3 * median(request_s), 1e3 * median(solve_s),
      on_device, 1e3 * median(update_s), median(iterations),
      static_cast<long long>(rows.back()["leaves"]), first_solve_s);
  json record =
      machine_record(runtime ? runtime->device() : DeviceEntry{}, cpu_description(threads));
  if (!runtime) record.erase("opencl_device");
  json fields = {{"scene", scene_path},
                 {"backend", backend},
                 {"eps", eps},
                 {"min_area", min_area},
                 {"max_depth", max_depth},
                 {"first_solve_s", first_solve_s},
                 {"median_request_s", median(request_s)},
                 {"median_solve_s", median(solve_s)},
                 {"median_update_s", median(update_s)},
                 {"relights", rows}};
  if (!device_s.empty()) fields["median_device_s"] = median(device_s);
  write_result(json_path, record, fields);
  return 0;
}

}  // namespace
}  // namespace radiosity

int main(int argc, char** argv) { return radiosity::run_main(radiosity::run, argc, argv); }
