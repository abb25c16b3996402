cmake_minimum_required(VERSION 3.25)
project(vkdemo LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Vulkan structs are initialised as {sType} and filled field by field: the warning would fire on each.
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)
# Nothing reads errno after a maths call or tests the floating-point exception flags: without
# them, std::sqrt needs no branch and GCC may compute both sides of a select, so the CPU loops over
# texels (normal-map decoding, the heights' quantisation) vectorise. No result changes.
add_compile_options(-fno-math-errno -fno-trapping-math)
# Release builds keep assert() alive too: VK_CHECK never depends on it, but tests read better with it.
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")

# CI's second build (.ci/run): AddressSanitizer and UndefinedBehaviorSanitizer on everything we
# compile, every report fatal. Line tables only (-g1): enough for the reports' stack traces.
option(VKDEMO_SANITIZE "Build with ASan + UBSan, errors fatal" OFF)
if(VKDEMO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1 -O1)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (tests/fuzz, clang only); tests/fuzz/run.sh runs them.
option(VKDEMO_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
# OpenImageIO through pkg-config: Debian 12's CMake config for it names /usr/include/opencv4,
# which exists only when libopencv-dev happens to be installed.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Intel ISA-L's deflate and zlib's checksums for the PNG encoder (src/core/io/png_encoder.cpp).
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
# JSON for writing glTF files (src/core/gltf/gltf_writer.cpp) and comparing them in the tests.
find_package(nlohmann_json 3 REQUIRED)
# Embree 3 casts the bake's rays (src/core/bake/bake.cpp).
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(glfw3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val)

include(cmake/Shaders.cmake)

# --- libraries: one per subsystem, each linking only what it uses (docs/architecture.md) ---------
# Headers are found from src/ ("core/io/image_io.h") and shaders/ (the GLSL/C++ shared headers);
# which subsystem may include which is checked by tests/check_layers.py.
add_library(vkdemo_headers INTERFACE)
target_include_directories(vkdemo_headers INTERFACE src shaders)
target_compile_definitions(vkdemo_headers INTERFACE GLM_FORCE_RADIANS GLM_FORCE_DEPTH_ZERO_TO_ONE)
target_link_libraries(vkdemo_headers INTERFACE glm::glm)

# vkdemo_subsystem(NAME FOLDER [PUBLIC deps...] [PRIVATE deps...]): a static library of FOLDER's
# .cpp files. The subsystems it links PUBLIC are the folders its files may include (with theirs in
# turn): the layers test (tests/check_layers.py) reads them from VKDEMO_LAYERS.
function(vkdemo_subsystem name folder)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${folder}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "/main\\.cpp$")
  add_library(${name} STATIC ${sources})
  target_link_libraries(${name} PUBLIC vkdemo_headers ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  set_property(GLOBAL PROPERTY VKDEMO_FOLDER_${name} ${folder})
  set(below "")
  foreach(dep ${ARG_PUBLIC})
    get_property(dep_folder GLOBAL PROPERTY VKDEMO_FOLDER_${dep})
    if(dep_folder)
      list(APPEND below ${dep_folder})
    endif()
  endforeach()
  string(REPLACE ";" "," below "${below}")
  set_property(GLOBAL APPEND PROPERTY VKDEMO_LAYERS "${folder}:${below}")
endfunction()

# core: pure C++ (no Vulkan), lowest first.
vkdemo_subsystem(vkdemo_io core/io PUBLIC PkgConfig::OIIO Threads::Threads PRIVATE PkgConfig::ISAL ZLIB::ZLIB TBB::tbb)
vkdemo_subsystem(vkdemo_maps core/maps PUBLIC vkdemo_io PRIVATE TBB::tbb)
vkdemo_subsystem(vkdemo_mesh core/mesh PRIVATE TBB::tbb)
vkdemo_subsystem(vkdemo_scene core/scene PUBLIC vkdemo_mesh vkdemo_maps)
vkdemo_subsystem(vkdemo_gltf core/gltf PUBLIC vkdemo_scene TinyGLTF::TinyGLTF PRIVATE nlohmann_json::nlohmann_json TBB::tbb)
vkdemo_subsystem(vkdemo_bake core/bake PUBLIC vkdemo_gltf PRIVATE embree TBB::tbb)

# --- shaders: name.stage.glsl -> SPIR-V in the build tree, embedded in the binary
file(GLOB SHADER_SOURCES CONFIGURE_DEPENDS shaders/*.glsl)
# The multigrid solver: one module per kernel (shaders/heights.h), so that creating a pipeline
# translates only that kernel's code (lavapipe: ~45 ms a pipeline, not ~100 for the whole file).
vkdemo_compile_shaders(vkdemo_shaders "${SHADER_SOURCES}" "heights.comp=HEIGHTS_KERNEL=0,1,2,3,4,5,6")

# gpu: the device and its objects; the compute passes; the renderer; the window's swapchain and overlay.
vkdemo_subsystem(vkdemo_gpu gpu PUBLIC vkdemo_io vkdemo_shaders Vulkan::Vulkan)
vkdemo_subsystem(vkdemo_passes gpu/passes PUBLIC vkdemo_gpu vkdemo_maps vkdemo_scene)
vkdemo_subsystem(vkdemo_render gpu/render PUBLIC vkdemo_passes vkdemo_gltf)
# The window (vkdemo --window): GLFW, and Dear ImGui 1.86 with its GLFW and Vulkan back ends
# compiled into Debian's static libimgui.a (pkg-config: imgui, which brings stb's include path).
vkdemo_subsystem(vkdemo_window gpu/window PUBLIC vkdemo_gpu glfw PkgConfig::IMGUI)

# cli: the commands (a library the tests link), the benchmarks, the window's command; main.cpp.
vkdemo_subsystem(vkdemo_cli cli PUBLIC vkdemo_render vkdemo_bake CLI11::CLI11)
vkdemo_subsystem(vkdemo_cli_bench cli/bench PUBLIC vkdemo_cli)
# `bench bake` runs Blender on the source tree's bench/blender_bake.py.
target_compile_definitions(vkdemo_cli_bench PRIVATE VKDEMO_BENCH_DIR="${CMAKE_SOURCE_DIR}/bench")
vkdemo_subsystem(vkdemo_cli_window cli/window PUBLIC vkdemo_cli vkdemo_window)
add_executable(vkdemo src/cli/main.cpp)
set_property(GLOBAL APPEND PROPERTY VKDEMO_LAYERS "main:cli,cli/bench,cli/window")
target_link_libraries(vkdemo PRIVATE vkdemo_cli vkdemo_cli_bench vkdemo_cli_window)
set_target_properties(vkdemo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# --- tests ----------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(VKDEMO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
