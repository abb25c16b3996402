# libFuzzer targets, one folder each: tests/fuzz/NAME/fuzz_NAME.cpp, seeds in tests/fuzz/NAME/corpus/.
# Run one with tests/fuzz/run.sh NAME SECONDS.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "VKDEMO_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# The code under test is compiled again with coverage instrumentation, so the fuzzer is guided
# by our branches (the image libraries are Debian's, uninstrumented).
function(vkdemo_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_library(fuzz_${name}_code STATIC ${F_SOURCES})
  target_compile_options(fuzz_${name}_code PRIVATE -fsanitize=fuzzer-no-link)
  target_link_libraries(fuzz_${name}_code PUBLIC ${F_LIBS})
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}/fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE fuzz_${name}_code)
endfunction()

vkdemo_add_fuzzer(image
  SOURCES ${CMAKE_SOURCE_DIR}/src/core/io/image_io.cpp ${CMAKE_SOURCE_DIR}/src/core/io/output_file.cpp
          ${CMAKE_SOURCE_DIR}/src/core/maps/height_image.cpp
  LIBS vkdemo_maps)
# Writes the seed corpus (tests/fuzz/image/corpus/ was made by it).
add_executable(fuzz_image_seeds image/make_seeds.cpp)
target_include_directories(fuzz_image_seeds PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(fuzz_image_seeds PRIVATE vkdemo_maps)

vkdemo_add_fuzzer(gltf
  SOURCES ${CMAKE_SOURCE_DIR}/src/core/gltf/gltf_loader.cpp
  LIBS vkdemo_gltf)
# tests/fuzz/gltf/corpus/ was written by tests/fuzz/gltf/make_seeds.py.

# The structure-aware glTF target: the loader as `vkdemo bake` reads meshes (its worldMesh is the
# baker's, so it links vkdemo_bake) and `vkdemo tangents`' reader and writer, with a mutator that
# edits the JSON (gltf_struct/gltf_mutator.h) and a guard on every file opened
# (gltf_struct/open_guard.h). Those two are the harness's own, built without coverage
# instrumentation: the fuzzer is guided by the loader's branches only.
vkdemo_add_fuzzer(gltf_struct
  SOURCES ${CMAKE_SOURCE_DIR}/src/core/gltf/gltf_loader.cpp ${CMAKE_SOURCE_DIR}/src/core/gltf/gltf_access.cpp
          ${CMAKE_SOURCE_DIR}/src/core/gltf/gltf_tangents.cpp
  LIBS vkdemo_bake)
add_library(fuzz_gltf_struct_harness STATIC gltf_struct/gltf_mutator.cpp gltf_struct/open_guard.cpp)
target_link_libraries(fuzz_gltf_struct_harness PUBLIC nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_link_libraries(fuzz_gltf_struct PRIVATE fuzz_gltf_struct_harness)
# tests/fuzz/gltf_struct/corpus/ was written by tests/fuzz/gltf_struct/make_seeds.py.
