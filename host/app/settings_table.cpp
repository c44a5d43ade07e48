// The settings a JSON scene's "solver" object and the command line share, one row each.
#include "app/settings_table.h"

#include <cmath>
#include <sstream>

#include "app/help_text.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

using nlohmann::json;

// A setting's value as the messages show it: numbers as C++ prints them, others as JSON.
std::string shown(const json& value) {
  if (!value.is_number()) return value.dump();
  std::ostringstream number;
  number << value.get<double>();
  return number.str();
}

// Stores a value already checked against its row's type and range; false for an unknown name.
struct Store {
  const json& value;
  bool operator()(Method* method) const { return parse_method(value.get<std::string>(), method); }
  bool operator()(Backend* backend) const {
    return parse_backend(value.get<std::string>(), backend);
  }
  bool operator()(FormFactorKind* kind) const {
    return parse_form_factor_kind(value.get<std::string>(), kind);
  }
  bool operator()(Clustering* clustering) const {
    return parse_clustering(value.get<std::string>(), clustering);
  }
  bool operator()(int* whole) const {
    *whole = value.get<int>();
    return true;
  }
  bool operator()(double* number) const {
    *number = value.get<double>();
    return true;
  }
  bool operator()(std::optional<double>* number) const {
    *number = value.get<double>();
    return true;
  }
};

// A stored value as the report shows it.
struct Reported {
  json operator()(const Method* method) const { return to_string(*method); }
  json operator()(const Backend* backend) const { return to_string(*backend); }
  json operator()(const FormFactorKind* kind) const { return to_string(*kind); }
  json operator()(const Clustering* clustering) const { return to_string(*clustering); }
  json operator()(const int* whole) const { return *whole; }
  json operator()(const double* number) const { return *number; }
  json operator()(const std::optional<double>* number) const {
    return *number ? json(**number) : json();
  }
};

}  // namespace

const std::vector<Setting>& settings_table() {
  static const std::vector<Setting> table = {
      {"method", kSolverGroup, SettingType::name, 0, 0,
       "jacobi, gauss-seidel, progressive, direct, hierarchical",
       "jacobi, gauss-seidel, progressive, direct (dense LU, small scenes only) or hierarchical "
       "(HSA91 quadtrees and links)",
       "jacobi", [](RunOptions& o) -> SettingField { return &o.solve.method; }, ReportWhen::always},
      {"backend", kSolverGroup, SettingType::name, 0, 0, "cpu, opencl",
       "cpu (double precision, every core) or opencl (float, any OpenCL 1.2 device; jacobi, "
       "progressive and hierarchical; gauss-seidel and direct are CPU methods)",
       "cpu", [](RunOptions& o) -> SettingField { return &o.solve.backend; }, ReportWhen::always},
      {"form_factor", kSolverGroup, SettingType::name, 0, 0, "point, disk, analytic",
       "analytic (point-to-polygon), disk or point", "analytic",
       [](RunOptions& o) -> SettingField { return &o.solve.form_factor.kind; }, ReportWhen::always},
      {"visibility_rays", kSolverGroup, SettingType::whole, 0, kMaxVisibilityRays, nullptr,
       "rays per element pair for occlusion; 0: no occlusion test", "16",
       [](RunOptions& o) -> SettingField { return &o.solve.visibility_rays; }, ReportWhen::always},
      {"receiver_samples", kSolverGroup, SettingType::whole, 1, 16, nullptr,
       "evaluate form factors at N x N points of each receiver", "1",
       [](RunOptions& o) -> SettingField { return &o.solve.form_factor.receiver_samples; },
       ReportWhen::always},
      {"max_edge", kSolverGroup, SettingType::positive, 0, 0, nullptr,
       "longest element edge; hierarchical radiosity refines the input polygons instead (the "
       "report's max_edge is then null)",
       "1/20 of the scene's bounding-box diagonal",
       [](RunOptions& o) -> SettingField { return &o.max_edge; }, ReportWhen::always},
      {"tolerance", kSolverGroup, SettingType::positive, 0, 0, nullptr,
       "stop when unconverged power / emitted power falls below this", "1e-4",
       [](RunOptions& o) -> SettingField { return &o.solve.tolerance; }, ReportWhen::always},
      {"max_iterations", kSolverGroup, SettingType::whole, 0, 1'000'000'000, nullptr,
       "cap on sweeps (1000), progressive shots (100 per element) or hierarchical iterations "
       "(100); the defaults grow for bright scenes, to 2 ln(1/tolerance) / (1 - the largest "
       "reflectance); 0: the method's cap; a solve stopped by its cap exits with code 3",
       "0", [](RunOptions& o) -> SettingField { return &o.solve.max_iterations; },
       ReportWhen::never},
      {"eps", kHierarchicalGroup, SettingType::positive, 0, 0, nullptr,
       "refine links carrying more than this fraction of the radiated power sum(A B)", "3e-5",
       [](RunOptions& o) -> SettingField { return &o.solve.hierarchical.eps; },
       ReportWhen::hierarchical},
      {"min_area", kHierarchicalGroup, SettingType::positive, 0, 0, nullptr,
       "smallest element as a fraction of the total area", "1e-5",
       [](RunOptions& o) -> SettingField { return &o.solve.hierarchical.min_area; },
       ReportWhen::hierarchical},
      {"max_depth", kHierarchicalGroup, SettingType::whole, 0, kMaxDepthLimit, nullptr,
       "levels below each input polygon", "9",
       [](RunOptions& o) -> SettingField { return &o.solve.hierarchical.max_depth; },
       ReportWhen::hierarchical},
      {"shadow_eps", kHierarchicalGroup, SettingType::fraction, 0, 0, nullptr,
       "partly occluded links refine down to this fraction of --eps; 0: down to --min-area and "
       "--max-depth",
       "1/16", [](RunOptions& o) -> SettingField { return &o.solve.hierarchical.shadow_eps; },
       ReportWhen::hierarchical},
      {"clustering", kHierarchicalGroup, SettingType::name, 0, 0, "auto, on, off",
       "clusters of input polygons above the quadtrees, linked to distant polygons in their "
       "place (CPU backend): on, off, or auto (on from 512 root polygons)",
       "auto", [](RunOptions& o) -> SettingField { return &o.solve.hierarchical.clustering; },
       ReportWhen::hierarchical},
      {"faint_rays", kHierarchicalGroup, SettingType::whole, 1, kMaxVisibilityRays, nullptr,
       "rays for the visibility of a faint link (it carries at most 1/64 of --eps and brings at "
       "most 1/64 of the mean radiosity) in a clustered solve; --visibility-rays or more: every "
       "link takes them all",
       "4", [](RunOptions& o) -> SettingField { return &o.solve.hierarchical.faint_rays; },
       ReportWhen::hierarchical},
  };
  return table;
}

std::string flag_of(const Setting& setting) {
  std::string flag = std::string("--") + setting.key;
  for (char& c : flag) c = c == '_' ? '-' : c;
  return flag;
}

const Setting* find_setting(const std::string& key) {
  for (const Setting& setting : settings_table()) {
    if (key == setting.key) return &setting;
  }
  return nullptr;
}

void apply_setting(const Setting& setting, const json& value, const std::string& where,
                   RunOptions& options) {
  switch (setting.type) {
    case SettingType::name:
      if (!value.is_string()) throw InputError(where, "must be a string");
      break;
    case SettingType::whole:
      if (!value.is_number_integer() || value.get<long long>() < setting.low ||
          value.get<long long>() > setting.high) {
        throw InputError(where, "must be a whole number from " + std::to_string(setting.low) +
                                    " to " + std::to_string(setting.high) + ", got " +
                                    shown(value));
      }
      break;
    case SettingType::positive:
      if (!value.is_number() || !(value.get<double>() > 0.0) ||
          !std::isfinite(value.get<double>())) {
        throw InputError(where, "must be a positive number, got " + shown(value));
      }
      break;
    case SettingType::fraction:
      if (!value.is_number() || !(value.get<double>() >= 0.0 && value.get<double>() <= 1.0)) {
        throw InputError(where, "must be a number from 0 to 1, got " + shown(value));
      }
      break;
  }
  if (!std::visit(Store{value}, setting.field(options))) {
    std::string what = setting.key;
    for (char& c : what) c = c == '_' ? ' ' : c;
    throw InputError(
        where, "unknown " + what + " '" + value.get<std::string>() + "' (" + setting.names + ")");
  }
}

void report_settings(const RunOptions& options, json& report) {
  for (const Setting& setting : settings_table()) {
    const bool reported =
        setting.reported == ReportWhen::always || (setting.reported == ReportWhen::hierarchical &&
                                                   options.solve.method == Method::hierarchical);
    // The field is only read.
    if (reported)
      report[setting.key] = std::visit(Reported{}, setting.field(const_cast<RunOptions&>(options)));
  }
}

}  // namespace radiosity
