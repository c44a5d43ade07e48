// RunOptions: everything one `radiosity` run was asked for, from flags and the scene file.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "live/live_server.h"
#include "scene/scene_file.h"
#include "solve/settings.h"

namespace radiosity {

// `radiosity serve`: where it listens, and the viewer's folder (empty: find_viewer_dir's).
struct ServeOptions {
  std::string host = kDefaultServeHost;
  int port = kDefaultServePort;
  std::string viewer_dir;
};

struct RunOptions {
  std::string scene_path;
  SolveSettings solve;
  std::optional<double> max_edge;  // unset: default_max_edge(scene)
  std::vector<std::string> images;
  std::vector<std::string> exports;  // .glb and .ply
  std::string iteration_images_dir;  // a numbered PNG per iteration; empty: none
  std::string report_path;
  std::string elements_path;
  int width = 512;
  int height = 512;
  std::optional<Camera> camera;  // unset: no image can be made
  bool flat = false;
  bool wireframe = false;
  double exposure_stops = 0.0;
  int supersample = 3;
  bool quiet = false;
  bool profile = false;
  std::optional<ServeOptions> serve;  // set for `radiosity serve`
};

// The flags as given; settings() merges them over a scene file.
class CommandLine {
 public:
  CommandLine();
  CLI::App& app() { return app_; }
  // Scene-file "solver" settings first, then the flags that were given; validates both.
  RunOptions resolve(const LoadedScene& loaded) const;
  const std::string& scene_path() const { return scene_path_; }
  bool serves() const { return serve_->parsed(); }
  bool list_devices() const { return list_devices_; }
  // Every default the scene loader would take is an error instead.
  bool strict() const { return strict_; }
  // Output paths and flag values that can be checked before the scene is loaded.
  void check_outputs() const;

 private:
  CLI::App app_;
  CLI::App* serve_ = nullptr;
  ServeOptions serve_options_;
  std::string scene_path_;
  // The flags of settings_table(), in its order, as given: a name, a whole number or a number.
  struct SettingFlag {
    std::string name;
    int whole = 0;
    double number = 0.0;
  };
  std::vector<SettingFlag> setting_flags_;
  int threads_ = 0;
  int links_of_ = -1;
  std::vector<std::string> images_, exports_;
  std::string iteration_images_;
  std::string report_, elements_;
  int width_ = 0, height_ = 0;
  std::string eye_, target_, up_;
  double fov_ = 0.0;
  bool flat_ = false, wireframe_ = false, quiet_ = false, list_devices_ = false, profile_ = false;
  bool strict_ = false;
  std::string device_;
  double exposure_ = 0.0;
  int supersample_ = 3;
};

}  // namespace radiosity
