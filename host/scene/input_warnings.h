// InputWarnings: what the loader forgave, one line per kind naming its first place and a count;
// under --strict the first forgiven fault is the InputError it would otherwise be.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace radiosity {

// One kind of forgiven fault: a key that names the kind, the fault ("a zero-area face") and
// what was done, for one and for many ("zero-area face dropped", "zero-area faces dropped").
// The texts of a kind's first occurrence are the ones shown.
struct WarningKind {
  std::string key;
  std::string fault;
  std::string one;
  std::string many;
};

class InputWarnings {
 public:
  explicit InputWarnings(bool strict) : strict_(strict) {}

  // Counts one occurrence at `where` ("file:line"); under --strict throws InputError there.
  void add(const WarningKind& kind, const std::string& where);
  // One line per kind in the order each was first seen, without "warning: ".
  std::vector<std::string> lines() const;

 private:
  struct Tally {
    WarningKind kind;
    std::string first_where;
    long long count = 0;
  };
  bool strict_;
  std::vector<Tally> tallies_;
  std::map<std::string, size_t> tally_of_;  // WarningKind::key -> index into tallies_
};

}  // namespace radiosity
