// InputWarnings: one line per kind of forgiven fault, or the first one as an error under --strict.
#include "scene/input_warnings.h"

#include "util/input_error.h"

namespace radiosity {

void InputWarnings::add(const WarningKind& kind, const std::string& where) {
  if (strict_) {
    throw InputError(where,
                     kind.fault + " (an error under --strict; without it: " + kind.one + ")");
  }
  const auto found = tally_of_.find(kind.key);
  if (found != tally_of_.end()) {
    ++tallies_[found->second].count;
    return;
  }
  tally_of_[kind.key] = tallies_.size();
  tallies_.push_back({kind, where, 1});
}

std::vector<std::string> InputWarnings::lines() const {
  std::vector<std::string> lines;
  for (const Tally& t : tallies_) {
    lines.push_back(t.count == 1 ? t.first_where + ": " + t.kind.one
                                 : t.first_where + ": " + std::to_string(t.count) + " " +
                                       t.kind.many + " (first here)");
  }
  return lines;
}

}  // namespace radiosity
