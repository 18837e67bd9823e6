# Catch2 v2 tests, one executable per module; every TEST_CASE is registered
# with CTest by catch_discover_tests, so `ctest -R name` picks single tests.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(balins_catch_main OBJECT catch_main.cpp)
target_link_libraries(balins_catch_main PUBLIC Catch2::Catch2)
# Catch2's runner (command line, reporters, assertion bookkeeping) compiled
# without optimization: at -O3 it is the second slowest file of the build,
# compiled again in every CI pass, and the tests' own code stays optimized.
target_compile_options(balins_catch_main PRIVATE -O0)

# `balins_tests`: every test executable that CTest runs in this build (what
# the sanitizer pass of tests/run_all.sh builds, instead of everything).
add_custom_target(balins_tests)

# Unity build of the test executables: CMake compiles the files of one test
# target BALINS_TEST_UNITY_BATCH at a time as one translation unit. A test file
# is small; most of its compile time is parsing Catch2, Eigen and the module
# headers and instantiating the same Eigen templates, which a batch does once.
# Each file's anonymous-namespace helpers must then have names of their own
# within the target (or the file gets SKIP_UNITY_BUILD_INCLUSION). OFF gives
# one object per file: faster rebuilds after editing a single test file.
option(BALINS_TEST_UNITY_BUILD "Compile each test executable's files in batches (unity build)" ON)
set(BALINS_TEST_UNITY_BATCH 7 CACHE STRING "Test files per unity translation unit")

# Test fixtures kept in the repository (tests/data/README.md; provenance and
# licences in third_party_notes.md). Read-only: tests write to BALINS_TEST_TMP_DIR.
set(BALINS_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# balins_add_test(<target> [SLOW] SOURCES <files...> LIBS <libs...>)
# SLOW labels every case "slow": run in the Release pass, skipped under the
# sanitizers (tests/run_all.sh) where they would take too long. With
# BALINS_SANITIZE a SLOW executable is not built by default and not
# registered with CTest: the sanitizer pass would build it and never run it.
function(balins_add_test target)
  cmake_parse_arguments(ARG "SLOW" "" "SOURCES;LIBS" ${ARGN})
  set(labels "")
  if(ARG_SLOW)
    set(labels LABELS slow)
  endif()
  set(not_run OFF)
  if(ARG_SLOW AND BALINS_SANITIZE)
    set(not_run ON)
  endif()
  if(not_run)
    add_executable(${target} EXCLUDE_FROM_ALL ${ARG_SOURCES} $<TARGET_OBJECTS:balins_catch_main>)
  else()
    add_executable(${target} ${ARG_SOURCES} $<TARGET_OBJECTS:balins_catch_main>)
    add_dependencies(balins_tests ${target})
  endif()
  target_link_libraries(${target} PRIVATE Catch2::Catch2 balins_warnings ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES
    UNITY_BUILD ${BALINS_TEST_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE ${BALINS_TEST_UNITY_BATCH})
  # The tests' own files at -O1 in Release: the libraries they check keep the
  # build's -O3, and -O3 on the Eigen-heavy test files (finite-difference
  # Jacobians of every factor) made them most of the build's compile time.
  # No test measures its own speed. Under the sanitizers (-O1 for the
  # libraries) the tests' own files at -O0: their compile CPU falls by 40 %
  # (test_solver's first unity batch 47 -> 27 s), while the sanitized tests'
  # summed time grows from 224 to 313 s and their wall time not at all, as
  # the longest tests spend it in the libraries (docs/measurements.md,
  # "Where the CI time goes").
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1> $<$<CONFIG:Sanitize>:-O0>)
  target_compile_definitions(${target} PRIVATE
    BALINS_TEST_DATA_DIR="${BALINS_TEST_DATA_DIR}"
    BALINS_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
  if(NOT not_run)
    catch_discover_tests(${target} TEST_PREFIX "${target}:" PROPERTIES TIMEOUT 900 ${labels})
  endif()
endfunction()

foreach(module solver imu lidar core tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
