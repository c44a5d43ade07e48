// The OpenCL backend: full-matrix Jacobi and progressive refinement on any OpenCL 1.2 device.
#include "solve/opencl/opencl_solver.h"

#include <algorithm>
#include <array>

#include "cl/kernel_source.h"
#include "shared/ambient_correction.h"
#include "solve/opencl/device_scene.h"
#include "solve/opencl/device_sum.h"
#include "solve/opencl/kernel_setup.h"
#include "solve/opencl/kernel_signatures.h"
#include "solve/progress.h"
#include "util/byte_format.h"
#include "util/input_error.h"

namespace radiosity {

namespace {

// Matrix entries per form-factor launch: bands keep single launches short (display watchdogs).
constexpr size_t kEntriesPerLaunch = size_t(1) << 24;
// Progressive refinement checks convergence (one 4-byte read) every this many shots.
constexpr int kShotsPerCheck = 16;

// The gather matrix in row bands, each within the device's largest single allocation.
struct MatrixBand {
  DeviceBuffer<cl_float> buffer;
  size_t first_row = 0, end_row = 0;
};

std::vector<MatrixBand> allocate_matrix(ClRuntime& runtime, size_t n, size_t stride) {
  const size_t row_bytes = stride * sizeof(float);
  const std::string what = "the form-factor matrix of " + std::to_string(n) + " elements";
  const DeviceEntry& device = runtime.device();
  // The vectors of a sweep take a few n-sized buffers besides the matrix.
  const size_t needed = n * row_bytes + 16 * n * sizeof(cl_float4);
  if (needed > device.global_memory) {
    throw InputError("opencl", what + " needs " + format_bytes(static_cast<double>(needed)) +
                                   ", but " + device.name + " has " +
                                   format_bytes(static_cast<double>(device.global_memory)) +
                                   "; use --method progressive, which needs no matrix, or a "
                                   "larger --max-edge");
  }
  const size_t rows_per_band = std::max<size_t>(1, device.max_allocation / row_bytes);
  std::vector<MatrixBand> bands;
  for (size_t row = 0; row < n; row += rows_per_band) {
    MatrixBand band;
    band.first_row = row;
    band.end_row = std::min(n, row + rows_per_band);
    band.buffer = DeviceBuffer<cl_float>(runtime, (band.end_row - row) * stride, what);
    bands.push_back(band);
  }
  return bands;
}

// FORM_FACTOR_SETTING_ARGS of shared/kernel_args.h, by name, for BoundKernel::set_from.
struct FormFactorSetting {
  FormFactorSetting(const SolveSettings& settings, int visibility_rays)
      : form_factor_kind(static_cast<cl_int>(settings.form_factor.kind)),
        receiver_samples(settings.form_factor.receiver_samples),
        rays(visibility_rays) {}
  cl_int form_factor_kind, receiver_samples, rays;
};

double kernel_seconds(ClRuntime& runtime, std::initializer_list<const char*> names) {
  double sum = 0.0;
  const auto& totals = runtime.profiler().totals();
  for (const char* name : names) {
    const auto found = totals.find(name);
    if (found != totals.end()) sum += found->second.seconds;
  }
  return sum;
}

Solution solve_jacobi_opencl(ClRuntime& runtime, const RadiosityProblem& problem,
                             const DeviceScene& scene, int rays, const SolveSettings& settings) {
  const size_t n = problem.size();
  const size_t stride = padded_row_length(n);
  const std::vector<MatrixBand> bands = allocate_matrix(runtime, n, stride);
  const cl::Program ff_program =
      runtime.build("formfactor_matrix", program_source("formfactor_matrix.cl"), group_options());
  BoundKernel<FormFactorMatrix> ff(ff_program);
  const DeviceBuffer<cl_int> row_links(runtime, n, "link counts");
  CL_CHECK(runtime.queue().enqueueFillBuffer(row_links, cl_int(0), 0, n * sizeof(cl_int)));
  const FormFactorSetting form_factor_setting(settings, rays);
  // Launches of at most kEntriesPerLaunch entries, inside one band each.
  const size_t rows_per_launch = std::max<size_t>(1, kEntriesPerLaunch / stride);
  const size_t width = round_up(stride, 64);
  for (const MatrixBand& band : bands) {
    for (size_t row = band.first_row; row < band.end_row; row += rows_per_launch) {
      const size_t end = std::min(band.end_row, row + rows_per_launch);
      using Ff = FormFactorMatrix;
      ff.set<Ff::n>(cl_int(n))
          .set<Ff::row_stride>(cl_int(stride))
          .set<Ff::row_begin>(cl_int(row))
          .set<Ff::row_end>(cl_int(end))
          .set<Ff::band>(band.buffer)
          .set<Ff::band_first_row>(cl_int(band.first_row))
          .set<Ff::row_links>(row_links)
          .set_from(form_factor_setting)
          .set_from(scene)
          .set_from(scene.bvh);
      ff.launch(runtime, cl::NDRange(width, end - row), cl::NDRange(64, 1));
      if (settings.progress) {
        CL_CHECK(runtime.queue().finish());
        settings.progress("form factors: row " + std::to_string(end) + " of " + std::to_string(n));
      }
    }
  }

  std::vector<cl_int> links(n);
  CL_CHECK(
      runtime.queue().enqueueReadBuffer(row_links, CL_TRUE, 0, n * sizeof(cl_int), links.data()));

  // B as three padded channel arrays, so a sweep reads K and B as float4 along the row.
  std::vector<float> channels[3];
  for (int c = 0; c < 3; ++c) {
    channels[c].assign(stride, 0.0f);
    for (size_t i = 0; i < n; ++i) channels[c][i] = static_cast<float>(problem.emission[i][c]);
  }
  DeviceBuffer<cl_float> b[2][3];
  for (auto& set : b) {
    for (int c = 0; c < 3; ++c) {
      set[c] = DeviceBuffer<cl_float>(runtime, stride, "radiosity");
      CL_CHECK(runtime.queue().enqueueWriteBuffer(set[c], CL_TRUE, 0, stride * sizeof(float),
                                                  channels[c].data()));
    }
  }
  const DeviceBuffer<cl_float4> row_sums(runtime, n, "per-element change");
  const DeviceBuffer<cl_float4> gains(runtime, n, "ambient gains");
  const DeviceBuffer<cl_float4> escapes(runtime, n, "ambient escapes");
  const cl::Program sweep_program =
      runtime.build("jacobi", program_source("jacobi.cl"), group_options());
  BoundKernel<JacobiSweep> sweep(sweep_program);
  BoundKernel<JacobiAmbient> ambient(sweep_program);
  DeviceSum<cl_float4> sum(runtime, n);

  const int max_sweeps =
      iteration_cap(settings, kDefaultMaxSweeps, max_reflectance(problem.reflectance));
  Solution solution;
  int current = 0;
  const auto read_radiosity = [&] {
    for (int c = 0; c < 3; ++c) {
      CL_CHECK(runtime.queue().enqueueReadBuffer(b[current][c], CL_TRUE, 0, n * sizeof(float),
                                                 channels[c].data()));
    }
    std::vector<glm::dvec3> radiosity(n);
    for (size_t i = 0; i < n; ++i) {
      radiosity[i] = glm::dvec3(channels[0][i], channels[1][i], channels[2][i]);
    }
    return radiosity;
  };
  std::array<double, 4> escape{};  // the rows' sums of escapes, from the first sweep
  while (solution.iterations < max_sweeps) {
    for (const MatrixBand& band : bands) {
      using Sweep = JacobiSweep;
      const DeviceBuffer<cl_float>(&from)[3] = b[current];
      const DeviceBuffer<cl_float>(&to)[3] = b[current ^ 1];
      sweep.set<Sweep::n>(cl_int(n))
          .set<Sweep::row_stride>(cl_int(stride))
          .set<Sweep::band_first_row>(cl_int(band.first_row))
          .set<Sweep::band>(band.buffer)
          .set<Sweep::b_red>(from[0])
          .set<Sweep::b_green>(from[1])
          .set<Sweep::b_blue>(from[2])
          .set<Sweep::next_red>(to[0])
          .set<Sweep::next_green>(to[1])
          .set<Sweep::next_blue>(to[2])
          .set<Sweep::row_sums>(row_sums)
          .set<Sweep::gains>(gains)
          .set<Sweep::escapes>(escapes)
          .set_from(scene);
      sweep.launch(runtime, (band.end_row - band.first_row) * kGroupSize);
    }
    current ^= 1;
    if (solution.iterations == 0) escape = sum(escapes, n);
    ++solution.iterations;
    const std::array<double, 4> sums = sum(row_sums, n);
    solution.residual = problem.emitted_power() > 0.0 ? sums[3] / problem.emitted_power() : 0.0;
    cl_float4 scale;
    for (int c = 0; c < 3; ++c) {
      scale.s[c] = static_cast<float>(ambient_scale(sums[c], escape[c], escape[3]));
    }
    scale.s[3] = 0.0f;
    ambient.set<JacobiAmbient::n>(cl_int(n))
        .set<JacobiAmbient::scale>(scale)
        .set<JacobiAmbient::gains>(gains)
        .set<JacobiAmbient::red>(b[current][0])
        .set<JacobiAmbient::green>(b[current][1])
        .set<JacobiAmbient::blue>(b[current][2]);
    ambient.launch(runtime, round_up(n, kGroupSize));
    report_progress(settings, "jacobi", "sweep", solution.iterations, "residual",
                    solution.residual);
    if (settings.on_iteration) settings.on_iteration(problem.mesh, read_radiosity());
    if (solution.residual <= settings.tolerance) {
      solution.converged = true;
      break;
    }
  }
  solution.radiosity = read_radiosity();
  for (cl_int count : links) solution.links += count;
  solution.timings_s["form_factors"] = kernel_seconds(runtime, {"formfactor_matrix"});
  solution.timings_s["solve"] =
      kernel_seconds(runtime, {"jacobi_sweep", "reduce_sum4", "jacobi_ambient"});
  return solution;
}

Solution solve_progressive_opencl(ClRuntime& runtime, const RadiosityProblem& problem,
                                  const DeviceScene& scene, int rays,
                                  const SolveSettings& settings) {
  const size_t n = problem.size();
  std::vector<cl_float4> initial(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3& e = problem.emission[i];
    initial[i] = {
        {static_cast<float>(e.x), static_cast<float>(e.y), static_cast<float>(e.z), 0.0f}};
  }
  // Named as the kernels' argument lists name them (shared/uniform_kernel_args.h).
  struct {
    DeviceBuffer<cl_float4> radiosity, radiosity_lost, unshot, shot;
    DeviceBuffer<cl_float> group_power, power;
    DeviceBuffer<cl_int> group_index, shooter, has_shot;
    DeviceBuffer<cl_uint> links;
    cl_int n, groups;
  } state;
  const size_t groups = std::min<size_t>(kGroupSize, (n + kGroupSize - 1) / kGroupSize);
  state.n = static_cast<cl_int>(n);
  state.groups = static_cast<cl_int>(groups);
  state.radiosity = DeviceBuffer<cl_float4>(runtime, n, "radiosity");
  state.radiosity_lost = DeviceBuffer<cl_float4>(runtime, n, "radiosity compensation");
  state.unshot = DeviceBuffer<cl_float4>(runtime, n, "unshot radiosity");
  state.shot = DeviceBuffer<cl_float4>(runtime, 1, "shot radiosity");
  state.group_power = DeviceBuffer<cl_float>(runtime, groups, "shooter selection");
  state.group_index = DeviceBuffer<cl_int>(runtime, groups, "shooter selection");
  state.shooter = DeviceBuffer<cl_int>(runtime, 2, "shooter");
  state.has_shot = DeviceBuffer<cl_int>(runtime, n, "shooter flags");
  state.links = DeviceBuffer<cl_uint>(runtime, 1, "link count");
  state.power = DeviceBuffer<cl_float>(runtime, n, "unshot power");
  const cl::Buffer& radiosity = state.radiosity;
  const cl::Buffer& unshot = state.unshot;
  CL_CHECK(runtime.queue().enqueueFillBuffer(state.radiosity_lost, cl_float4{}, 0,
                                             n * sizeof(cl_float4)));
  CL_CHECK(runtime.queue().enqueueWriteBuffer(radiosity, CL_TRUE, 0, n * sizeof(cl_float4),
                                              initial.data()));
  CL_CHECK(runtime.queue().enqueueWriteBuffer(unshot, CL_TRUE, 0, n * sizeof(cl_float4),
                                              initial.data()));
  CL_CHECK(runtime.queue().enqueueFillBuffer(state.has_shot, cl_int(0), 0, n * sizeof(cl_int)));
  CL_CHECK(runtime.queue().enqueueFillBuffer(state.links, cl_uint(0), 0, sizeof(cl_uint)));

  const cl::Program program =
      runtime.build("progressive", program_source("progressive.cl"), group_options());
  // Each kernel keeps its arguments from launch to launch: set once, by name.
  BoundKernel<SelectInGroups> select_groups(program);
  select_groups.set_from(state).set_from(scene);
  BoundKernel<SelectShooter> select(program);
  select.set_from(state);
  BoundKernel<Shoot> shoot(program);
  shoot.set_from(state).set_from(FormFactorSetting(settings, rays)).set_from(scene).set_from(
      scene.bvh);
  BoundKernel<UnshotPower> weigh(program);
  weigh.set_from(state).set_from(scene);
  DeviceSum<cl_float> sum(runtime, n);
  const auto unshot_fraction = [&] {
    weigh.launch(runtime, round_up(n, kGroupSize));
    return problem.emitted_power() > 0.0 ? sum(state.power, n) / problem.emitted_power() : 0.0;
  };

  const long long max_shots = settings.max_iterations > 0
                                  ? settings.max_iterations
                                  : static_cast<long long>(default_iteration_cap(
                                        kDefaultMaxShotsPerElement, max_reflectance(problem.reflectance),
                                        settings.tolerance)) *
                                        static_cast<long long>(n);
  const auto read_radiosity = [&] {
    std::vector<cl_float4> result(n);
    CL_CHECK(runtime.queue().enqueueReadBuffer(radiosity, CL_TRUE, 0, n * sizeof(cl_float4),
                                               result.data()));
    std::vector<glm::dvec3> values(n);
    for (size_t i = 0; i < n; ++i) {
      values[i] = glm::dvec3(result[i].s[0], result[i].s[1], result[i].s[2]);
    }
    return values;
  };
  Solution solution;
  while (true) {
    if (solution.iterations % kShotsPerCheck == 0 || solution.iterations >= max_shots) {
      solution.residual = unshot_fraction();
      report_progress(settings, "progressive", "shot", solution.iterations, "unshot",
                      solution.residual);
      if (solution.residual <= settings.tolerance) {
        solution.converged = true;
        break;
      }
      if (solution.iterations >= max_shots) break;
    }
    select_groups.launch(runtime, groups * kGroupSize);
    select.launch(runtime, kGroupSize);
    shoot.launch(runtime, round_up(n, 64), 64);
    ++solution.iterations;
    if (settings.on_iteration) settings.on_iteration(problem.mesh, read_radiosity());
  }
  cl_uint link_count = 0;
  CL_CHECK(runtime.queue().enqueueReadBuffer(state.links, CL_TRUE, 0, sizeof link_count,
                                             &link_count));
  solution.links = link_count;
  solution.radiosity = read_radiosity();
  solution.timings_s["form_factors"] = kernel_seconds(runtime, {"shoot"});
  solution.timings_s["solve"] =
      kernel_seconds(runtime, {"select_in_groups", "select_shooter", "unshot_power", "reduce_sum"});
  return solution;
}

}  // namespace

Solution solve_opencl(ClRuntime& runtime, const RadiosityProblem& problem, const PolygonBvh* bvh,
                      const SolveSettings& settings) {
  const int rays = bvh ? settings.visibility_rays : 0;
  const DeviceScene scene(runtime, problem, bvh);
  if (settings.method == Method::progressive) {
    return solve_progressive_opencl(runtime, problem, scene, rays, settings);
  }
  return solve_jacobi_opencl(runtime, problem, scene, rays, settings);
}

}  // namespace radiosity
