// The settings a JSON scene's "solver" object and the command line share, one row each: key,
// flag, help, range, default, where the value is stored and what the report calls it. The flags,
// --help, the check of a scene's "solver" keys, the validation and the report all read the
// table, so a new setting is one row of settings_table().
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "app/run_options.h"

namespace radiosity {

// What a value must be: one of some names, a whole number in [low, high], a positive finite
// number, or a number from 0 to 1.
enum class SettingType { name, whole, positive, fraction };

// Where a setting is stored: the enums take names, int a whole number, the doubles a number.
using SettingField =
    std::variant<Method*, Backend*, FormFactorKind*, Clustering*, int*, double*, std::optional<double>*>;

// When the report carries a setting: always, only for hierarchical radiosity, or never.
enum class ReportWhen { always, hierarchical, never };

struct Setting {
  const char* key;  // the scene file's "solver" key; the flag is --key with '-' for '_'
  const char* group;
  SettingType type;
  long long low, high;  // whole: the range
  const char* names;    // name: the names it takes, for messages
  const char* help;
  const char* default_value;  // as --help shows it
  SettingField (*field)(RunOptions& options);
  ReportWhen reported;  // under `key`, the value as stored (an enum by its name)
};

const std::vector<Setting>& settings_table();

// "--max-edge" for "max_edge".
std::string flag_of(const Setting& setting);
// The row of `key`, or null.
const Setting* find_setting(const std::string& key);
// Checks `value` against the row's type and range and stores it; throws InputError at `where`.
void apply_setting(const Setting& setting, const nlohmann::json& value, const std::string& where,
                   RunOptions& options);
// The settings the report carries for the solve `options` asked for.
void report_settings(const RunOptions& options, nlohmann::json& report);

}  // namespace radiosity
