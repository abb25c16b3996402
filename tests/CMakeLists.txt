find_package(GTest REQUIRED)
find_package(TinyGLTF REQUIRED) # tests build and inspect glTF files with it
include(GoogleTest)

file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(vkdemo_tests ${TEST_SOURCES})
# The one numeric-option rule is tested in process, without a command line around it.
target_sources(vkdemo_tests PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/option_checks.cpp)
# So are the window's camera controls and key map (the window itself runs as the program, under Xvfb).
target_sources(vkdemo_tests PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/viewer_controls.cpp)
target_link_libraries(vkdemo_tests PRIVATE vkdemo_gpu CLI11::CLI11 TinyGLTF::TinyGLTF ZLIB::ZLIB GTest::gtest GTest::gtest_main)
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
target_compile_definitions(vkdemo_tests PRIVATE
  VKDEMO_NODE="${NODE_EXECUTABLE}"
  VKDEMO_GLTF_VALIDATOR="${CMAKE_SOURCE_DIR}/tools/validate-gltf.js"
  VKDEMO_BINARY="$<TARGET_FILE:vkdemo>"
  VKDEMO_FAULT_SHIM="$<TARGET_FILE:vkdemo_fault_shim>"
  VKDEMO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  VKDEMO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(vkdemo_tests vkdemo vkdemo_fault_shim)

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
if(VKDEMO_SANITIZE)
  # One ctest test per GoogleTest test: .ci/run's sanitizer stage leaves out single heavy tests by name.
  gtest_discover_tests(vkdemo_tests
    PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600
    DISCOVERY_TIMEOUT 60)
else()
  # One ctest test per suite, in one process (tests/add_suite_tests.cmake says why). A single test:
  # build/tests/vkdemo_tests --gtest_filter=Suite.Name, with the environment above.
  set(SUITE_TESTS_FILE ${CMAKE_CURRENT_BINARY_DIR}/vkdemo_suite_tests.cmake)
  # The fast tier (`ctest -L fast`, docs/testing.md): the suites that check each subsystem in a
  # few seconds each, for the edit-test loop; the whole suite stays what CI runs.
  set(FAST_SUITES
    PngDecoder PngEncoder OutputFileTest TemporaryNames OutputNames DecodeLimitsTest Signals # io
    Tangents Both/TangentMethods Shapes                                  # meshes and tangent frames
    NormalsCpu HeightsCpu Material ReliefDepthTest                       # maps, material, scene
    GltfLoad TangentsGltf                                                # glTF
    BakeRaster BakeFrame BakePadding BakeFlat BakeCurved                 # baking
    VkCheck GpuErrors PipelineCache PipelineCacheGpu RenderDraws RenderModes RenderGoldens
    LightingTest SpecularAaTest                                          # gpu and rendering
    OptionRule ViewerControls Swapchain WindowCli)                       # command line and window
  string(REPLACE ";" "," FAST_SUITES_ARG "${FAST_SUITES}")
  add_custom_command(TARGET vkdemo_tests POST_BUILD
    COMMAND ${CMAKE_COMMAND} -D TEST_EXECUTABLE=$<TARGET_FILE:vkdemo_tests> -D OUTPUT=${SUITE_TESTS_FILE}
            -D WORKING_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR} "-DTEST_ENV=${TEST_ENV}" -D TIMEOUT=1800
            -D FAST_SUITES=${FAST_SUITES_ARG}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/add_suite_tests.cmake
    VERBATIM)
  # Before the first build there is no list: ctest then shows one failing test saying so.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/vkdemo_suite_tests_include.cmake
       "if(EXISTS \"${SUITE_TESTS_FILE}\")\n  include(\"${SUITE_TESTS_FILE}\")\n"
       "else()\n  add_test(vkdemo_tests_NOT_BUILT vkdemo_tests_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/vkdemo_suite_tests_include.cmake)
endif()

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
