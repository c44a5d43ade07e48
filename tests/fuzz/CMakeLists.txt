# libFuzzer harnesses for the scene inputs (RADIOSITY_FUZZ=ON, with clang): the OBJ/MTL reader
# and the JSON scene file. Seeds are in corpus_obj_reader/ and corpus_scene_json/.
foreach(harness fuzz_obj_reader fuzz_scene_json)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE radiosity_core)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
