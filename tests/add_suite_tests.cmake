# Run after each build of the test executable (cmake -P): writes OUTPUT, which ctest includes, with
# one ctest test per GoogleTest suite, named after the suite, running the suite's tests in one
# process. Why not one process per test: before main() runs, each process spends about 0.5 s of
# CPU in the dynamic loader, binding the ~270 shared libraries that Debian's OpenImageIO brings;
# for 160 tests that was most of a warm `ctest -j2` on two cores.
# Inputs: TEST_EXECUTABLE, OUTPUT, WORKING_DIRECTORY, TEST_ENV (a list), TIMEOUT, FAST_SUITES
# (comma-separated: those suites get the label "fast", for `ctest -L fast`), SKIP (comma-separated
# GoogleTest patterns left out of every suite; a suite left with none is not registered).
execute_process(COMMAND "${TEST_EXECUTABLE}" --gtest_list_tests
                OUTPUT_VARIABLE listing ERROR_VARIABLE errors RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "${TEST_EXECUTABLE} --gtest_list_tests failed (${result}): ${errors}")
endif()
# Suites are the unindented lines, "Suite." or "Prefix/Suite." (parameterised), maybe followed by
# "  # TypeParam = ..."; the indented lines under them are their tests.
string(REPLACE "\n" ";" lines "${listing}")
set(suites "")
foreach(line IN LISTS lines)
  if(line MATCHES "^([A-Za-z0-9_/]+)\\.")
    list(APPEND suites "${CMAKE_MATCH_1}")
  endif()
endforeach()
list(REMOVE_DUPLICATES suites)
if(NOT suites)
  message(FATAL_ERROR "${TEST_EXECUTABLE} lists no tests")
endif()
string(REPLACE "," ";" FAST_SUITES "${FAST_SUITES}")
string(REPLACE "," ";" SKIP "${SKIP}")
set(negative "")
if(SKIP)
  string(REPLACE ";" ":" negative "${SKIP}")
  set(negative "-${negative}")
endif()
set(script "")
foreach(suite IN LISTS suites)
  list(FIND SKIP "${suite}.*" skipped)
  if(skipped GREATER -1)
    continue()
  endif()
  set(labels "")
  list(FIND FAST_SUITES "${suite}" fast)
  if(fast GREATER -1)
    set(labels " LABELS fast")
  endif()
  string(APPEND script "add_test([=[${suite}]=] [=[${TEST_EXECUTABLE}]=] [=[--gtest_filter=${suite}.*${negative}]=])\n"
         "set_tests_properties([=[${suite}]=] PROPERTIES WORKING_DIRECTORY [=[${WORKING_DIRECTORY}]=] "
         "ENVIRONMENT [=[${TEST_ENV}]=] TIMEOUT ${TIMEOUT}${labels})\n")
endforeach()
file(WRITE "${OUTPUT}" "${script}")
