find_package(GTest REQUIRED)
find_package(TinyGLTF REQUIRED) # tests build and inspect glTF files with it
include(GoogleTest)

# Two executables: the headless tests, which link no window library, and the window's (the
# camera controls and key map in process, the window itself as the program under Xvfb).
set(WINDOW_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_window.cpp)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TEST_SOURCES ${WINDOW_TEST_SOURCES})
add_executable(vkdemo_tests ${TEST_SOURCES})
target_link_libraries(vkdemo_tests PRIVATE vkdemo_cli TinyGLTF::TinyGLTF ZLIB::ZLIB GTest::gtest GTest::gtest_main)
add_executable(vkdemo_window_tests ${WINDOW_TEST_SOURCES})
target_link_libraries(vkdemo_window_tests PRIVATE vkdemo_cli_window GTest::gtest GTest::gtest_main)
set(TEST_EXECUTABLES vkdemo_tests vkdemo_window_tests)
# The tests' own code is checks and fixtures: -O1 compiles it in about four fifths of the time;
# the code under test keeps the build's optimisation.
foreach(exe ${TEST_EXECUTABLES})
  target_compile_options(${exe} PRIVATE -O1)
endforeach()
# Preloaded into vkdemo by the fault tests: failures no file system gives on demand.
add_library(vkdemo_fault_shim SHARED shim/fault_shim.cpp)
target_link_libraries(vkdemo_fault_shim PRIVATE ${CMAKE_DL_LIBS})
# Keeps dlclose()d libraries mapped for LeakSanitizer (tests/sanitizers/keep_loaded.cpp). Built
# without the sanitizers: it is preloaded into every process of the run, ctest and sh included.
if(VKDEMO_SANITIZE)
  add_library(vkdemo_keep_loaded SHARED ${CMAKE_SOURCE_DIR}/tests/sanitizers/keep_loaded.cpp)
  set_target_properties(vkdemo_keep_loaded PROPERTIES COMPILE_OPTIONS "" LINK_OPTIONS "")
endif()
# The Khronos glTF-Validator (tools/validate-gltf.js, installed by scripts/install-deps.sh). The
# tests that validate fail, with a message saying what to install, where node or it is missing.
find_program(NODE_EXECUTABLE node)
if(NOT NODE_EXECUTABLE)
  message(WARNING "node not found: the tests that run the glTF-Validator will fail (run scripts/install-deps.sh)")
elseif(NOT EXISTS ${CMAKE_SOURCE_DIR}/tools/node_modules/gltf-validator/package.json)
  message(WARNING "tools/node_modules/gltf-validator is missing: the tests that run the glTF-Validator will fail "
                  "(run scripts/install-deps.sh, or npm ci in tools/)")
endif()
foreach(exe ${TEST_EXECUTABLES})
  target_compile_definitions(${exe} PRIVATE
    VKDEMO_NODE="${NODE_EXECUTABLE}"
    VKDEMO_GLTF_VALIDATOR="${CMAKE_SOURCE_DIR}/tools/validate-gltf.js"
    VKDEMO_BINARY="$<TARGET_FILE:vkdemo>"
    VKDEMO_FAULT_SHIM="$<TARGET_FILE:vkdemo_fault_shim>"
    VKDEMO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    VKDEMO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_dependencies(${exe} vkdemo vkdemo_fault_shim)
endforeach()

# Every test runs on lavapipe's CPU device with validation on (tests call the program or the
# library with validation enabled; see tests/test_util.h). XDG_RUNTIME_DIR keeps the loader quiet.
# The ICD file is named after the architecture (lvp_icd.x86_64.json, lvp_icd.aarch64.json ...).
file(GLOB LAVAPIPE_ICDS /usr/share/vulkan/icd.d/lvp_icd.*.json)
if(NOT LAVAPIPE_ICDS)
  message(FATAL_ERROR "The tests run on lavapipe, and no /usr/share/vulkan/icd.d/lvp_icd.*.json was found: "
                      "install the package mesa-vulkan-drivers")
endif()
# A multiarch system may have several: prefer this machine's own architecture.
set(LAVAPIPE_ICD /usr/share/vulkan/icd.d/lvp_icd.${CMAKE_SYSTEM_PROCESSOR}.json)
if(NOT EXISTS ${LAVAPIPE_ICD})
  list(GET LAVAPIPE_ICDS 0 LAVAPIPE_ICD)
endif()
# The pipeline cache (src/gpu/pipeline_cache.h) in the build tree: tests neither read nor fill the
# user's own, and a fresh build starts cold.
set(TEST_ENV "VK_ICD_FILENAMES=${LAVAPIPE_ICD};XDG_RUNTIME_DIR=/tmp;VKDEMO_VALIDATE=1;VKDEMO_PIPELINE_CACHE=${CMAKE_BINARY_DIR}/pipeline-cache")
# One ctest test per suite, in one process (tests/add_suite_tests.cmake says why). A single test:
# build/tests/vkdemo_tests --gtest_filter=Suite.Name, with the environment above.
# The sanitizer build (.ci/run's second stage) leaves out the image tests whose work is lavapipe
# rasterising and tessellating hundreds of frames, the presets' level-64 displacement references
# among them (ASan's allocator makes tessellation on lavapipe ~17x slower); our code in them
# (loading, upload, recording) runs in every other test there too. The window tests (Xvfb, X11
# and xcb, whose process-lifetime allocations LeakSanitizer reports) run in the first build only.
set(SANITIZER_SKIPS "")
if(VKDEMO_SANITIZE)
  set(SANITIZER_SKIPS RenderTest.DisplacementCovers* RenderTest.ApproximationLadder* RenderTest.EveryModeDiffers*
      KhronosCells.* GltfCli.EveryModeOnAModel* TechniqueTest.* PresetTest.* WindowTest.*)
endif()
# The fast tier (`ctest -L fast`, docs/testing.md): the suites that check each subsystem in a
# few seconds each, for the edit-test loop; the whole suite stays what CI runs.
set(FAST_SUITES
  PngDecoder PngEncoder OutputFileTest TemporaryNames OutputNames DecodeLimitsTest Signals # io
  Tangents Both/TangentMethods Shapes                                  # meshes and tangent frames
  NormalsCpu HeightsCpu Material ReliefDepthTest                       # maps, material, scene
  GltfLoad GltfWriter TangentsGltf                                     # glTF
  BakeRaster BakeFrame BakePadding BakeFlat BakeCurved                 # baking
  VkCheck GpuErrors PipelineCache PipelineCacheGpu RenderDraws RenderModes RenderGoldens
  LightingTest SpecularAaTest                                          # gpu and rendering
  OptionRule ViewerControls Swapchain WindowCli)                       # command line and window
string(REPLACE ";" "," FAST_SUITES_ARG "${FAST_SUITES}")
string(REPLACE ";" "," SKIPS_ARG "${SANITIZER_SKIPS}")
foreach(exe ${TEST_EXECUTABLES})
  set(SUITE_TESTS_FILE ${CMAKE_CURRENT_BINARY_DIR}/${exe}_suites.cmake)
  add_custom_command(TARGET ${exe} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -D TEST_EXECUTABLE=$<TARGET_FILE:${exe}> -D OUTPUT=${SUITE_TESTS_FILE}
            -D WORKING_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR} "-DTEST_ENV=${TEST_ENV}" -D TIMEOUT=1800
            -D FAST_SUITES=${FAST_SUITES_ARG} "-DSKIP=${SKIPS_ARG}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/add_suite_tests.cmake
    VERBATIM)
  # Before the first build there is no list: ctest then shows one failing test saying so.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${exe}_suites_include.cmake
       "if(EXISTS \"${SUITE_TESTS_FILE}\")\n  include(\"${SUITE_TESTS_FILE}\")\n"
       "else()\n  add_test(${exe}_NOT_BUILT ${exe}_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/${exe}_suites_include.cmake)
endforeach()

# Every include in src/ points down the subsystems' link lines (tests/check_layers.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
get_property(layers GLOBAL PROPERTY VKDEMO_LAYERS)
string(REPLACE ";" "\n" layers "${layers}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/layers.txt "${layers}\n")
add_test(NAME layers COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
         ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/layers.txt)
set_tests_properties(layers PROPERTIES LABELS fast)

# spirv-val on every module the build produced.
get_property(spv_files GLOBAL PROPERTY VKDEMO_SPV_FILES)
if(SPIRV_VAL)
  foreach(spv ${spv_files})
    get_filename_component(name ${spv} NAME)
    add_test(NAME spirv-val.${name} COMMAND ${SPIRV_VAL} --target-env vulkan1.3 ${spv})
    set_tests_properties(spirv-val.${name} PROPERTIES LABELS fast)
  endforeach()
else()
  message(FATAL_ERROR "spirv-val (package spirv-tools) is needed for the tests")
endif()
