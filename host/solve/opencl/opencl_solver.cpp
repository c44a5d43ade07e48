// The OpenCL backend: full-matrix Jacobi and progressive refinement on any OpenCL 1.2 device.
#include "solve/opencl/opencl_solver.h"

#include <algorithm>
#include <array>

#include "cl/kernel_source.h"
#include "shared/ambient_correction.h"
#include "solve/opencl/device_scene.h"
#include "solve/opencl/device_sum.h"
#include "solve/opencl/kernel_setup.h"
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
  cl::Buffer buffer;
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
    band.buffer = runtime.allocate((band.end_row - row) * row_bytes, what);
    bands.push_back(band);
  }
  return bands;
}

void set_form_factor_args(cl::Kernel& kernel, int first, const SolveSettings& settings, int rays) {
  CL_CHECK(kernel.setArg(first, static_cast<cl_int>(settings.form_factor.kind)));
  CL_CHECK(kernel.setArg(first + 1, static_cast<cl_int>(settings.form_factor.receiver_samples)));
  CL_CHECK(kernel.setArg(first + 2, static_cast<cl_int>(rays)));
}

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
  cl::Kernel ff = make_kernel(ff_program, "formfactor_matrix");
  CL_CHECK(ff.setArg(0, static_cast<cl_int>(n)));
  CL_CHECK(ff.setArg(1, static_cast<cl_int>(stride)));
  set_form_factor_args(ff, 4, settings, rays);
  const int matrix_arg = scene.bind_coupling(ff, 7);
  cl::Buffer row_links = runtime.allocate(n * sizeof(cl_int), "link counts");
  CL_CHECK(runtime.queue().enqueueFillBuffer(row_links, cl_int(0), 0, n * sizeof(cl_int)));
  CL_CHECK(ff.setArg(matrix_arg + 2, row_links));
  // Launches of at most kEntriesPerLaunch entries, inside one band each.
  const size_t rows_per_launch = std::max<size_t>(1, kEntriesPerLaunch / stride);
  const size_t width = round_up(stride, 64);
  for (const MatrixBand& band : bands) {
    CL_CHECK(ff.setArg(matrix_arg, band.buffer));
    CL_CHECK(ff.setArg(matrix_arg + 1, static_cast<cl_int>(band.first_row)));
    for (size_t row = band.first_row; row < band.end_row; row += rows_per_launch) {
      const size_t end = std::min(band.end_row, row + rows_per_launch);
      CL_CHECK(ff.setArg(2, static_cast<cl_int>(row)));
      CL_CHECK(ff.setArg(3, static_cast<cl_int>(end)));
      runtime.launch(ff, "formfactor_matrix", cl::NDRange(width, end - row), cl::NDRange(64, 1));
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
  cl::Buffer b[2][3];
  for (auto& set : b) {
    for (int c = 0; c < 3; ++c) {
      set[c] = runtime.allocate(stride * sizeof(float), "radiosity");
      CL_CHECK(runtime.queue().enqueueWriteBuffer(set[c], CL_TRUE, 0, stride * sizeof(float),
                                                  channels[c].data()));
    }
  }
  cl::Buffer row_sums = runtime.allocate(n * sizeof(cl_float4), "per-element change");
  cl::Buffer gains = runtime.allocate(n * sizeof(cl_float4), "ambient gains");
  cl::Buffer escapes = runtime.allocate(n * sizeof(cl_float4), "ambient escapes");
  const cl::Program sweep_program =
      runtime.build("jacobi", program_source("jacobi.cl"), group_options());
  cl::Kernel sweep = make_kernel(sweep_program, "jacobi_sweep");
  CL_CHECK(sweep.setArg(0, static_cast<cl_int>(n)));
  CL_CHECK(sweep.setArg(1, static_cast<cl_int>(stride)));
  CL_CHECK(sweep.setArg(7, scene.emission));
  CL_CHECK(sweep.setArg(8, scene.reflectance));
  CL_CHECK(sweep.setArg(9, scene.areas));
  CL_CHECK(sweep.setArg(13, row_sums));
  CL_CHECK(sweep.setArg(14, gains));
  CL_CHECK(sweep.setArg(15, escapes));
  cl::Kernel ambient = make_kernel(sweep_program, "jacobi_ambient");
  CL_CHECK(ambient.setArg(0, static_cast<cl_int>(n)));
  CL_CHECK(ambient.setArg(2, gains));
  DeviceSum sum(runtime, n, 4);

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
    for (int c = 0; c < 3; ++c) {
      CL_CHECK(sweep.setArg(4 + c, b[current][c]));
      CL_CHECK(sweep.setArg(10 + c, b[current ^ 1][c]));
    }
    for (const MatrixBand& band : bands) {
      CL_CHECK(sweep.setArg(2, static_cast<cl_int>(band.first_row)));
      CL_CHECK(sweep.setArg(3, band.buffer));
      runtime.launch(sweep, "jacobi_sweep",
                     cl::NDRange((band.end_row - band.first_row) * kGroupSize),
                     cl::NDRange(kGroupSize));
    }
    current ^= 1;
    if (solution.iterations == 0) escape = sum.lanes(escapes, n);
    ++solution.iterations;
    const std::array<double, 4> sums = sum.lanes(row_sums, n);
    solution.residual = problem.emitted_power() > 0.0 ? sums[3] / problem.emitted_power() : 0.0;
    cl_float4 scale;
    for (int c = 0; c < 3; ++c) {
      scale.s[c] = static_cast<float>(ambient_scale(sums[c], escape[c], escape[3]));
    }
    scale.s[3] = 0.0f;
    CL_CHECK(ambient.setArg(1, scale));
    for (int c = 0; c < 3; ++c) CL_CHECK(ambient.setArg(3 + c, b[current][c]));
    runtime.launch(ambient, "jacobi_ambient", cl::NDRange(round_up(n, kGroupSize)),
                   cl::NDRange(kGroupSize));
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
  cl::Buffer radiosity = runtime.allocate(n * sizeof(cl_float4), "radiosity");
  cl::Buffer radiosity_lost = runtime.allocate(n * sizeof(cl_float4), "radiosity compensation");
  CL_CHECK(runtime.queue().enqueueFillBuffer(radiosity_lost, cl_float4{}, 0,
                                             n * sizeof(cl_float4)));
  cl::Buffer unshot = runtime.allocate(n * sizeof(cl_float4), "unshot radiosity");
  CL_CHECK(runtime.queue().enqueueWriteBuffer(radiosity, CL_TRUE, 0, n * sizeof(cl_float4),
                                              initial.data()));
  CL_CHECK(runtime.queue().enqueueWriteBuffer(unshot, CL_TRUE, 0, n * sizeof(cl_float4),
                                              initial.data()));
  const size_t groups = std::min<size_t>(kGroupSize, (n + kGroupSize - 1) / kGroupSize);
  cl::Buffer group_power = runtime.allocate(groups * sizeof(float), "shooter selection");
  cl::Buffer group_index = runtime.allocate(groups * sizeof(int), "shooter selection");
  cl::Buffer shooter = runtime.allocate(2 * sizeof(cl_int), "shooter");
  cl::Buffer has_shot = runtime.allocate(n * sizeof(cl_int), "shooter flags");
  cl::Buffer links = runtime.allocate(sizeof(cl_uint), "link count");
  CL_CHECK(runtime.queue().enqueueFillBuffer(has_shot, cl_int(0), 0, n * sizeof(cl_int)));
  CL_CHECK(runtime.queue().enqueueFillBuffer(links, cl_uint(0), 0, sizeof(cl_uint)));
  cl::Buffer shot = runtime.allocate(sizeof(cl_float4), "shot radiosity");
  cl::Buffer power = runtime.allocate(n * sizeof(float), "unshot power");

  const cl::Program program =
      runtime.build("progressive", program_source("progressive.cl"), group_options());
  cl::Kernel select_groups = make_kernel(program, "select_in_groups");
  set_args(select_groups, 0, static_cast<cl_int>(n), unshot, scene.areas, group_power,
           group_index);
  cl::Kernel select = make_kernel(program, "select_shooter");
  set_args(select, 0, static_cast<cl_int>(groups), group_power, group_index, unshot, shooter, shot,
           has_shot);
  cl::Kernel shoot = make_kernel(program, "shoot");
  CL_CHECK(shoot.setArg(0, static_cast<cl_int>(n)));
  set_form_factor_args(shoot, 1, settings, rays);
  const int next = scene.bind_coupling(shoot, 4);
  set_args(shoot, next, scene.reflectance, shooter, shot, radiosity, radiosity_lost, unshot, links);
  cl::Kernel weigh = make_kernel(program, "unshot_power");
  set_args(weigh, 0, static_cast<cl_int>(n), unshot, scene.areas, power);
  DeviceSum sum(runtime, n);
  const auto unshot_fraction = [&] {
    runtime.launch(weigh, "unshot_power", cl::NDRange(round_up(n, kGroupSize)),
                   cl::NDRange(kGroupSize));
    return problem.emitted_power() > 0.0 ? sum(power, n) / problem.emitted_power() : 0.0;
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
    runtime.launch(select_groups, "select_in_groups", cl::NDRange(groups * kGroupSize),
                   cl::NDRange(kGroupSize));
    runtime.launch(select, "select_shooter", cl::NDRange(kGroupSize), cl::NDRange(kGroupSize));
    runtime.launch(shoot, "shoot", cl::NDRange(round_up(n, 64)), cl::NDRange(64));
    ++solution.iterations;
    if (settings.on_iteration) settings.on_iteration(problem.mesh, read_radiosity());
  }
  cl_uint link_count = 0;
  CL_CHECK(runtime.queue().enqueueReadBuffer(links, CL_TRUE, 0, sizeof link_count, &link_count));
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
