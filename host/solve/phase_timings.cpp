// The per-phase totals of a hierarchical solve, as both solvers report them.
#include "solve/phase_timings.h"

namespace radiosity {

void sum_phase_timings(const std::vector<IterationStats>& iterations,
                       std::map<std::string, double>& timings) {
  for (const char* phase : {"refine", "form_factors", "visibility", "gather", "push_pull"}) {
    timings[phase] = 0.0;
  }
  for (const IterationStats& it : iterations) {
    timings["refine"] += it.refine_s;
    timings["form_factors"] += it.form_factors_s;
    timings["visibility"] += it.visibility_s;
    timings["gather"] += it.gather_s;
    timings["push_pull"] += it.push_pull_s;
  }
}

}  // namespace radiosity
