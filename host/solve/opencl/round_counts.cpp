// RoundCountsReader: a refine round's counts, read back once per round.
#include "solve/opencl/round_counts.h"

#include <cstring>

#include "solve/opencl/phase_timer.h"

namespace radiosity {

std::string RoundCountsReader::layout_options() {
  return " -DLEVEL_COUNT=" + std::to_string(kMaxLevels) +
         " -DROUND_LEVELS_AT=" + std::to_string(kLevelsAt) +
         " -DROUND_ADDED_AT=" + std::to_string(kAddedAt) +
         " -DROUND_CHANGE_AT=" + std::to_string(kChangeAt);
}

RoundCountsReader::RoundCountsReader(ClRuntime& runtime, const DeviceBuffer<cl_uint>& counts,
                                     BoundKernel<CopyRoundCounts>& copy, bool read_queue,
                                     size_t root_count, size_t& transferred)
    : runtime_(runtime),
      counts_(counts),
      copy_(copy),
      read_queue_(read_queue),
      transferred_(transferred),
      read_memory_(runtime, kCount * sizeof(cl_uint), "refine round counts' read") {
  if (read_queue_) {
    copied_ = DeviceBuffer<cl_uint>(runtime, kCount, "refine round counts' copy");
    // Its buffers stay for the whole solve.
    copy_.set<CopyRoundCounts::count>(cl_int(kCount))
        .set<CopyRoundCounts::round_counts>(counts_)
        .set<CopyRoundCounts::counts_read>(copied_);
  }
  restart({root_count});
}

void RoundCountsReader::restart(const std::vector<size_t>& level_sizes) {
  std::vector<cl_uint> start(kCount, 0);
  for (size_t l = 0; l < level_sizes.size() && l < kMaxLevels; ++l) {
    start[kLevelsAt + l] = static_cast<cl_uint>(level_sizes[l]);
  }
  CL_CHECK(runtime_.queue().enqueueWriteBuffer(counts_, CL_TRUE, 0, kCount * sizeof(cl_uint),
                                               start.data()));
  transferred_ += kCount * sizeof(cl_uint);
}

RoundCountsReader::~RoundCountsReader() {
  // An event never enqueued has no object, and waiting on it does nothing.
  if (read_()) read_.wait();
}

void RoundCountsReader::start() {
  read_ = cl::Event();
  if (read_queue_) {
    // A copy read on the read queue: the work queue goes on to the kernels behind the read at
    // once (the copy's launch counts under its own name).
    const std::vector<cl::Event> copied = {
        copy_.launch_with_event(runtime_, round_up(kCount, kGroupSize))};
    host_timed(runtime_, "read round counts", [&] {
      CL_CHECK(runtime_.queue().flush());
      CL_CHECK(runtime_.read_queue().enqueueReadBuffer(
          copied_, CL_FALSE, 0, read_memory_.size(), read_memory_.data(), &copied, &read_));
      CL_CHECK(runtime_.read_queue().flush());
    });
  } else {
    host_timed(runtime_, "read round counts", [&] {
      CL_CHECK(runtime_.queue().enqueueReadBuffer(counts_, CL_FALSE, 0, read_memory_.size(),
                                                  read_memory_.data(), nullptr, &read_));
      CL_CHECK(runtime_.queue().flush());
    });
  }
}

RoundCounts RoundCountsReader::finish(cl_int counters) {
  host_timed(runtime_, "wait for read", [&] { CL_CHECK(read_.wait()); });
  if (runtime_.profiling()) runtime_.profiler().record_for_trace("read round counts", read_);
  read_ = cl::Event();
  const cl_uint* values = static_cast<const cl_uint*>(read_memory_.data());
  transferred_ += read_memory_.size();
  level_sizes_.assign(values + kLevelsAt, values + kLevelsAt + kMaxLevels);
  float change = 0.0f;
  std::memcpy(&change, &values[kChangeAt], sizeof change);
  return {values[counters], values[counters + 1], values[kAddedAt], change};
}

}  // namespace radiosity
