# The tests: GoogleTest, one executable, every case registered with ctest.
include(GoogleTest)

file(GLOB TEST_SOURCES CONFIGURE_DEPENDS test_*.cpp)
if(NOT HTTPLIB_FOUND)
  list(FILTER TEST_SOURCES EXCLUDE REGEX "test_live_server\\.cpp$")
endif()
add_executable(radiosity_tests ${TEST_SOURCES})
target_link_libraries(radiosity_tests PRIVATE radiosity_live GTest::gtest_main)
# Some tests write and read images of their own with OpenImageIO.
if(OpenImageIO_FOUND)
  target_link_libraries(radiosity_tests PRIVATE radiosity_oiio)
endif()
if(HTTPLIB_FOUND)
  target_link_libraries(radiosity_tests PRIVATE PkgConfig::HTTPLIB)
endif()
target_compile_definitions(radiosity_tests PRIVATE
  RADIOSITY_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  RADIOSITY_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  RADIOSITY_VIEWER_DIR="${PROJECT_SOURCE_DIR}/viewer"
  RADIOSITY_BINARY="$<TARGET_FILE:radiosity>")
add_dependencies(radiosity_tests radiosity)
gtest_discover_tests(radiosity_tests DISCOVERY_TIMEOUT 60)

# The exported .glb through the Khronos validator, and the viewer in headless Chromium (on an
# exported file, and under radiosity serve where the build has it).
set(VIEWER_TEST_MODES validate screenshot)
if(HTTPLIB_FOUND)
  list(APPEND VIEWER_TEST_MODES live)
endif()
foreach(mode ${VIEWER_TEST_MODES})
  add_test(NAME viewer.${mode}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/viewer/run_viewer_test.sh ${mode} $<TARGET_FILE:radiosity>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/viewer-${mode})
  set_tests_properties(viewer.${mode} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()

# The scene generator (scenes/generate_scenes.py) at small sizes: the same bytes every run,
# triangles that grow as its parameters say, scenes the program loads and solves.
add_test(NAME generated_scenes
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_generated_scenes.py ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/generated-scenes)
set_tests_properties(generated_scenes PROPERTIES TIMEOUT 300)

# The input-size series (bench/input_scaling.py) on two small offices and on building floors of
# one and two rooms: their rows and fitted exponents well formed.
add_test(NAME input_scaling
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_input_scaling.py ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/input-scaling)
set_tests_properties(input_scaling PROPERTIES TIMEOUT 300)

# The comparison of two elements files (bench/compare_elements.py) on files of known distances.
add_test(NAME compare_elements
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_compare_elements.py
          ${CMAKE_CURRENT_BINARY_DIR}/compare-elements)

# The accuracy-time suite's quick sweep (bench/accuracy_suite.py): its outputs well formed. It
# needs images and bench/compare_images, so OpenImageIO.
if(OpenImageIO_FOUND)
  add_test(NAME accuracy_suite.quick
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_accuracy_suite.py ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/accuracy-suite)
  set_tests_properties(accuracy_suite.quick PROPERTIES TIMEOUT 900)
endif()
