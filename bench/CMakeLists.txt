# Benchmarks and validation tools: the reference path tracer and the image comparison.
if(OpenImageIO_FOUND)
  add_executable(pathtrace pathtrace.cpp)
  target_link_libraries(pathtrace PRIVATE radiosity_output CLI11::CLI11)

  add_executable(compare_images compare_images.cpp)
  target_link_libraries(compare_images PRIVATE radiosity_output radiosity_oiio CLI11::CLI11)
else()
  message(STATUS "OpenImageIO not found: pathtrace and compare_images are left out of this build")
endif()
