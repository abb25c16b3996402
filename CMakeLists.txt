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
# Intel ISA-L's deflate and zlib's checksums for the PNG encoder (src/core/png_encoder.cpp).
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
# JSON for rewriting glTF files (src/core/gltf_tangents.cpp) and comparing them in the tests.
find_package(nlohmann_json 3 REQUIRED)
# Embree 3 casts the bake's rays (src/core/bake.cpp).
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)
# The window (vkdemo --window): GLFW, and Dear ImGui 1.86 with its GLFW and Vulkan back ends
# compiled into Debian's static libimgui.a (pkg-config: imgui, which brings stb's include path).
find_package(glfw3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val)

include(cmake/Shaders.cmake)

# --- pure C++: maths, images, meshes, tangents (no Vulkan) -------------------
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
add_library(vkdemo_core STATIC ${CORE_SOURCES})
target_include_directories(vkdemo_core PUBLIC src shaders)
target_link_libraries(vkdemo_core PUBLIC glm::glm PkgConfig::OIIO TBB::tbb Threads::Threads TinyGLTF::TinyGLTF
                      nlohmann_json::nlohmann_json embree
  PRIVATE PkgConfig::ISAL ZLIB::ZLIB)
target_compile_definitions(vkdemo_core PUBLIC GLM_FORCE_RADIANS GLM_FORCE_DEPTH_ZERO_TO_ONE)

# --- shaders: name.stage.glsl -> SPIR-V in the build tree, embedded in the binary
file(GLOB SHADER_SOURCES CONFIGURE_DEPENDS shaders/*.glsl)
# The multigrid solver: one module per kernel (shaders/heights.h), so that creating a pipeline
# translates only that kernel's code (lavapipe: ~45 ms a pipeline, not ~100 for the whole file).
vkdemo_compile_shaders(vkdemo_shaders "${SHADER_SOURCES}" "heights.comp=HEIGHTS_KERNEL=0,1,2,3,4,5,6")

# --- Vulkan code --------------------------------------------------------------
file(GLOB GPU_SOURCES CONFIGURE_DEPENDS src/gpu/*.cpp)
add_library(vkdemo_gpu STATIC ${GPU_SOURCES})
target_link_libraries(vkdemo_gpu PUBLIC vkdemo_core vkdemo_shaders Vulkan::Vulkan glfw PkgConfig::IMGUI)

# --- the command line -----------------------------------------------------------
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(vkdemo ${CLI_SOURCES})
target_link_libraries(vkdemo PRIVATE vkdemo_gpu CLI11::CLI11)
# `bench bake` runs Blender on the source tree's bench/blender_bake.py.
target_compile_definitions(vkdemo PRIVATE VKDEMO_BENCH_DIR="${CMAKE_SOURCE_DIR}/bench")
set_target_properties(vkdemo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# --- tests ----------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(VKDEMO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
