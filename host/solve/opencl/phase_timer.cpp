// PhaseClock: device time by the phase its kernels count in.
#include "solve/opencl/phase_timer.h"

#include "solve/opencl/hierarchy_kernels.h"

namespace radiosity {

namespace {

// Kernels by the phase of IterationStats their device time counts in ("fill" is the name the
// fills launch under).
const char* const kRefineKernels[] = {
    DecideLinks::kName,   ScanBlocks::kName,      AddBlockPrefix::kName,  AddBlockOffsets::kName,
    SplitNodes::kName,    ScanMergedSizes::kName, ScatterMerged::kName,   OrderArrivals::kName,
    CopyRoundCounts::kName, "fill"};
const char* const kFormFactorKernels[] = {CandidateFormFactors::kName};
// replace_links makes a round's replacements, takes their F, casts their rays and runs the
// oracle on them: rays dominate.
const char* const kVisibilityKernels[] = {CandidateVisibility::kName, ReplaceLinks::kName};
const char* const kGatherKernels[] = {GatherLinks::kName};
const char* const kPushPullKernels[] = {PullLeaves::kName, PullLevel::kName, PullTopLevels::kName,
                                        AddAmbient::kName, SumRadiatedPower::kName};

template <size_t N>
double phase_seconds(KernelProfiler& profiler, const char* const (&names)[N]) {
  double sum = 0.0;
  const auto& totals = profiler.totals();
  for (const char* name : names) {
    const auto found = totals.find(name);
    if (found != totals.end()) sum += found->second.seconds;
  }
  return sum;
}

}  // namespace

PhaseClock PhaseClock::read(KernelProfiler& profiler) {
  profiler.collect();
  return {phase_seconds(profiler, kRefineKernels), phase_seconds(profiler, kFormFactorKernels),
          phase_seconds(profiler, kVisibilityKernels), phase_seconds(profiler, kGatherKernels),
          phase_seconds(profiler, kPushPullKernels)};
}

void PhaseClock::since(const PhaseClock& before, IterationStats& iteration) const {
  iteration.refine_s = refine - before.refine;
  iteration.form_factors_s = form_factors - before.form_factors;
  iteration.visibility_s = visibility - before.visibility;
  iteration.gather_s = gather - before.gather;
  iteration.push_pull_s = push_pull - before.push_pull;
}

void add_phase_timings(const HierarchyStats& stats, std::map<std::string, double>& timings) {
  for (const char* phase : {"refine", "form_factors", "visibility", "gather", "push_pull"}) {
    timings[phase] = 0.0;
  }
  for (const IterationStats& it : stats.iterations) {
    timings["refine"] += it.refine_s;
    timings["form_factors"] += it.form_factors_s;
    timings["visibility"] += it.visibility_s;
    timings["gather"] += it.gather_s;
    timings["push_pull"] += it.push_pull_s;
  }
}

double host_seconds(const ClRuntime& runtime, const char* what) {
  const auto& totals = runtime.host_totals();
  const auto found = totals.find(what);
  return found == totals.end() ? 0.0 : found->second.seconds;
}

}  // namespace radiosity
