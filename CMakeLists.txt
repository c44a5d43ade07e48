# Top-level build: the solver core, image output, the `radiosity` command, tests and benchmarks.
cmake_minimum_required(VERSION 3.20)
project(radiosity VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RADIOSITY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RADIOSITY_TESTS "Build the tests" ON)
option(RADIOSITY_IMAGES "Build image output (needs OpenImageIO)" ON)
option(RADIOSITY_FUZZ "Build the libFuzzer harnesses of tests/fuzz (needs clang)" OFF)

add_compile_options(-Wall -Wextra)
if(RADIOSITY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Every target is instrumented for coverage; only the harnesses link libFuzzer's main.
if(RADIOSITY_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(OpenCL REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# cpp-httplib for `radiosity serve`: Debian builds it as a library and states its flags (TLS,
# compression) in pkg-config, which the header's declarations must be compiled with. Without it
# (a bare GPU machine, bench/gpu_machine.sh) the build leaves live mode's server out.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
endif()
if(NOT HTTPLIB_FOUND)
  message(STATUS "cpp-httplib not found: radiosity serve is left out of this build")
endif()
# OpenImageIO by hand: Debian 12's CMake package names include folders of optional
# dependencies (OpenCV) that need not be installed. Of the programs, only the image module links
# it (host/image_io/image_codec.h says why); the tests and compare_images read images with it.
if(RADIOSITY_IMAGES)
  find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h)
  find_library(OIIO_LIBRARY OpenImageIO)
  find_library(OIIO_UTIL_LIBRARY OpenImageIO_Util)
endif()
if(RADIOSITY_IMAGES AND OIIO_INCLUDE_DIR AND OIIO_LIBRARY AND OIIO_UTIL_LIBRARY)
  set(OpenImageIO_FOUND TRUE)
  add_library(radiosity_oiio INTERFACE)
  target_include_directories(radiosity_oiio INTERFACE ${OIIO_INCLUDE_DIR})
  target_link_libraries(radiosity_oiio INTERFACE ${OIIO_LIBRARY} ${OIIO_UTIL_LIBRARY})
else()
  set(OpenImageIO_FOUND FALSE)
  message(STATUS "OpenImageIO not found: images (--image) are left out of this build")
endif()

# The programs find the image module in the installed libdir's radiosity/ folder, relative to
# their own, or else in this build folder (host/image_io/image_codec_loader.cpp).
include(GNUInstallDirs)
set(IMAGE_MODULE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/radiosity)
file(RELATIVE_PATH IMAGE_MODULE_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/radiosity)
set_source_files_properties(host/image_io/image_codec_loader.cpp PROPERTIES COMPILE_DEFINITIONS
  "RADIOSITY_IMAGE_MODULE_FROM_PROGRAM=\"${IMAGE_MODULE_FROM_BINDIR}\";RADIOSITY_IMAGE_MODULE_BUILD_DIR=\"${CMAKE_BINARY_DIR}\"")
if(OpenImageIO_FOUND)
  add_library(radiosity_image_io MODULE host/image_io/oiio_codec.cpp)
  target_include_directories(radiosity_image_io PRIVATE host)
  target_link_libraries(radiosity_image_io PRIVATE radiosity_oiio)
  set_target_properties(radiosity_image_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# Kernels and the headers they share with the host, embedded so the program runs anywhere.
file(GLOB KERNEL_FILES CONFIGURE_DEPENDS kernels/*.cl)
set(SHARED_HEADERS host/shared/kernel_args.h host/shared/hierarchy_kernel_args.h
    host/shared/uniform_kernel_args.h host/shared/primitive_kernel_args.h
    host/shared/formfactor.h host/shared/pair_formfactor.h host/shared/sampling.h
    host/shared/hierarchy_geometry.h host/shared/hierarchical_link.h host/shared/ambient_correction.h)
set(EMBEDDED_SOURCES ${CMAKE_BINARY_DIR}/generated/embedded_sources.h)
list(TRANSFORM SHARED_HEADERS PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE SHARED_HEADER_PATHS)
string(REPLACE ";" "|" EMBED_INPUTS "${SHARED_HEADER_PATHS};${KERNEL_FILES}")
add_custom_command(OUTPUT ${EMBEDDED_SOURCES}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${EMBEDDED_SOURCES} "-DINPUTS=${EMBED_INPUTS}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_sources.cmake
  DEPENDS ${KERNEL_FILES} ${SHARED_HEADER_PATHS} cmake/embed_sources.cmake
  COMMENT "Embedding OpenCL kernels" VERBATIM)

# The solver core: scene, mesh, form factors, visibility, OpenCL runtime and solvers; no images.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS
  host/util/*.cpp host/geometry/*.cpp host/scene/*.cpp host/mesh/*.cpp host/formfactor/*.cpp
  host/visibility/*.cpp host/cl/*.cpp host/solve/*.cpp host/solve/cpu/*.cpp host/solve/opencl/*.cpp
  host/image_io/image_codec_loader.cpp)
add_library(radiosity_core STATIC ${CORE_SOURCES} ${EMBEDDED_SOURCES})
target_include_directories(radiosity_core PUBLIC host ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(radiosity_core PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  OpenCL::OpenCL ${CMAKE_DL_LIBS})
# The scene loader averages diffuse textures (map_Kd) where the image module is built.
if(OpenImageIO_FOUND)
  add_dependencies(radiosity_core radiosity_image_io)
  target_compile_definitions(radiosity_core PRIVATE RADIOSITY_HAVE_TEXTURES=1)
endif()
target_compile_definitions(radiosity_core PUBLIC GLM_FORCE_XYZW_ONLY
  RADIOSITY_VERSION="${PROJECT_VERSION}")

# The .cpp files of host/<folder> into <out>, less <optional_source> (the one that needs an
# optional dependency) where the variable named <found> is false.
function(host_sources out folder found optional_source)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/${folder}/*.cpp)
  if(NOT ${found})
    list(REMOVE_ITEM sources ${PROJECT_SOURCE_DIR}/host/${folder}/${optional_source})
  endif()
  set(${out} ${sources} PARENT_SCOPE)
endfunction()

# RADIOSITY_HAVE_<feature> tells <target> and its users whether the variable named <found> is
# true, and where it is, <target> links <dependency> (with <scope>) unless that is empty.
function(optional_dependency target found scope dependency feature)
  if(${found})
    if(dependency)
      target_link_libraries(${target} ${scope} ${dependency})
    endif()
    target_compile_definitions(${target} PUBLIC RADIOSITY_HAVE_${feature}=1)
  else()
    target_compile_definitions(${target} PUBLIC RADIOSITY_HAVE_${feature}=0)
  endif()
endfunction()

# Outputs: elements CSV, report JSON and, where the image module is built, images.
host_sources(OUTPUT_SOURCES output OpenImageIO_FOUND image_file.cpp)
add_library(radiosity_output STATIC ${OUTPUT_SOURCES})
target_link_libraries(radiosity_output PUBLIC radiosity_core)
optional_dependency(radiosity_output OpenImageIO_FOUND PUBLIC "" IMAGES)

# Live mode (`radiosity serve`): the resident session and its HTTP server. The viewer's files
# are found installed or, failing that, in this source tree.
host_sources(LIVE_SOURCES live HTTPLIB_FOUND live_server.cpp)
add_library(radiosity_live STATIC ${LIVE_SOURCES})
target_link_libraries(radiosity_live PUBLIC radiosity_output)
target_compile_definitions(radiosity_live PRIVATE
  RADIOSITY_SOURCE_VIEWER_DIR="${PROJECT_SOURCE_DIR}/viewer")
optional_dependency(radiosity_live HTTPLIB_FOUND PRIVATE PkgConfig::HTTPLIB SERVE)

# The commit `radiosity --version` names, looked up at every build.
set(GIT_COMMIT_HEADER ${CMAKE_BINARY_DIR}/generated/git_commit.h)
add_custom_target(radiosity_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${GIT_COMMIT_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${GIT_COMMIT_HEADER} VERBATIM)

host_sources(APP_SOURCES app HTTPLIB_FOUND serve_command.cpp)
add_executable(radiosity ${APP_SOURCES})
add_dependencies(radiosity radiosity_git_commit)
target_link_libraries(radiosity PRIVATE radiosity_live CLI11::CLI11)

# The man page is the program's --help, made from the program just built.
set(MAN_PAGE ${CMAKE_BINARY_DIR}/radiosity.1)
add_custom_command(OUTPUT ${MAN_PAGE}
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:radiosity> -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${MAN_PAGE} -P ${PROJECT_SOURCE_DIR}/cmake/man_page.cmake
  DEPENDS radiosity cmake/man_page.cmake COMMENT "Writing the man page" VERBATIM)
add_custom_target(radiosity_man_page ALL DEPENDS ${MAN_PAGE})

install(TARGETS radiosity RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(OpenImageIO_FOUND)
  install(TARGETS radiosity_image_io LIBRARY DESTINATION ${IMAGE_MODULE_INSTALL_DIR})
endif()
install(FILES ${MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The viewer for `radiosity serve` (viewer_dir.h), with three.js where npm installed it.
set(VIEWER_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/radiosity/viewer)
install(FILES viewer/index.html viewer/viewer.js viewer/walk_controls.js viewer/live.js
        DESTINATION ${VIEWER_INSTALL_DIR})
install(DIRECTORY viewer/node_modules/three/build viewer/node_modules/three/examples
        DESTINATION ${VIEWER_INSTALL_DIR}/node_modules/three OPTIONAL)

add_subdirectory(bench)
if(RADIOSITY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(RADIOSITY_TESTS)
  find_package(GTest QUIET)
  if(GTest_FOUND)
    enable_testing()
    add_subdirectory(tests)
  else()
    message(STATUS "GoogleTest not found: the tests are left out of this build")
  endif()
endif()
