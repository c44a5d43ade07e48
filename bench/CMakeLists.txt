# Benchmarks and validation tools: the CPU-vs-OpenCL benchmarks (full-matrix and progressive;
# hierarchical), what skipping unneeded effects saves (skip_benchmark), live mode's relight (needs
# cpp-httplib), the reference path tracer and the image comparison (the last two need
# OpenImageIO).
add_executable(benchmark benchmark.cpp)
target_link_libraries(benchmark PRIVATE radiosity_core CLI11::CLI11)
add_executable(hierarchical_benchmark hierarchical_benchmark.cpp)
target_link_libraries(hierarchical_benchmark PRIVATE radiosity_core CLI11::CLI11)
add_executable(skip_benchmark skip_benchmark.cpp)
target_link_libraries(skip_benchmark PRIVATE radiosity_core CLI11::CLI11)

if(HTTPLIB_FOUND)
  add_executable(live_benchmark live_benchmark.cpp)
  target_link_libraries(live_benchmark PRIVATE radiosity_live PkgConfig::HTTPLIB CLI11::CLI11)
  target_compile_definitions(live_benchmark PRIVATE
    RADIOSITY_SOURCE_VIEWER_DIR="${PROJECT_SOURCE_DIR}/viewer")
endif()

if(OpenImageIO_FOUND)
  add_executable(pathtrace pathtrace.cpp)
  target_link_libraries(pathtrace PRIVATE radiosity_output CLI11::CLI11)

  add_executable(compare_images compare_images.cpp)
  target_link_libraries(compare_images PRIVATE radiosity_output radiosity_oiio CLI11::CLI11)
else()
  message(STATUS "OpenImageIO not found: pathtrace and compare_images are left out of this build")
endif()
