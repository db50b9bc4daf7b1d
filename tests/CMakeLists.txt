find_package(GTest REQUIRED)
find_library(MPFR_LIBRARY mpfr REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)
find_library(GMPXX_LIBRARY gmpxx REQUIRED)  # exact rationals (mpq_class) for the fuzzers' oracles

# Where the repository lives.
set(IVM_SOURCE_DIR ${PROJECT_SOURCE_DIR})
# The ITF1788 vectors are vendored under tests/data (Apache 2.0, see NOTICE).
set(IVM_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# Test code is heavy to compile (GoogleTest, nlohmann/json, std::regex, each
# instantiated per test program) and light to run: the library and the
# command it calls do the work, built as the build type says. So the tests
# are built at -O1, and at -O0 under the sanitizers (a third of the compile
# time of -O2 there), and the headers they share are precompiled once.
if(IVM_SANITIZE)
  # The tests are instrumented like the library: leaving them plain (it
  # would halve the sanitizer build) breaks Eigen, whose inline allocation
  # differs under AddressSanitizer, so a matrix allocated in a test and
  # freed in the library is a heap-buffer-overflow.
  set(IVM_TEST_OPTIONS ${IVM_WARNINGS} -O0)
else()
  set(IVM_TEST_OPTIONS ${IVM_WARNINGS} -O1)
endif()

# The support code every test program shares, compiled once (not once per
# test program: that doubled the test build's compile units).
add_library(ivm_test_support STATIC support/test_support.cpp support/mpfr_reference.cpp support/rs274_oracle.cpp
            support/differential_evaluator.cpp support/differential_spec.cpp support/differential_generator.cpp
            support/differential_judge.cpp support/optimize_spec.cpp support/optimize_oracle.cpp
            support/law_oracle.cpp support/gcode_timeline.cpp support/gnuplot_svg.cpp support/seed_gough_model.cpp
            support/soundness_checks.cpp support/compile_checks.cpp support/plot_svg.cpp)
target_include_directories(ivm_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(ivm_test_support PRIVATE ${IVM_TEST_OPTIONS})
# One precompiled header for every test program (REUSE_FROM below): the
# third-party and standard headers most of them include (none of the
# project's: included in every test file, their names would meet the
# tests' own under `using namespace ivm`).
target_precompile_headers(ivm_test_support PRIVATE
  <gtest/gtest.h> <nlohmann/json.hpp> <mpfr.h>
  <algorithm> <cmath> <cstdio> <cstdlib> <filesystem> <fstream> <functional> <map> <random> <regex> <set>
  <sstream> <string> <vector>)
if(IVM_SANITIZE)
  target_compile_definitions(ivm_test_support PUBLIC IVM_SANITIZED_BUILD=1)
endif()
target_compile_definitions(ivm_test_support PUBLIC
  IVM_SOURCE_DIR="${IVM_SOURCE_DIR}"
  IVM_TEST_DATA="${IVM_TEST_DATA}"
  IVM_BINARY="$<TARGET_FILE:ivmotion_cli>")
target_link_libraries(ivm_test_support PUBLIC ivmotion_lib GTest::gtest GTest::gtest_main
                      ${MPFR_LIBRARY} ${GMPXX_LIBRARY} ${GMP_LIBRARY} fmt::fmt-header-only nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS})  # dlopen: LinuxCNC's posemath as an oracle

# One executable per tests/test_*.cpp, each one ctest entry.
file(GLOB IVM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${IVM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${IVM_TEST_OPTIONS})
  target_link_libraries(${name} PRIVATE ivm_test_support)
  target_precompile_headers(${name} REUSE_FROM ivm_test_support)
  add_dependencies(${name} ivmotion_cli)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endforeach()

# A consumer project: find_package(ivmotion) from an installed tree.
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DIVM_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DIVM_CONSUMER_SRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DIVM_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)

# The verifier's parts and the box search under it, one test file per part,
# in one executable.
file(GLOB IVM_VERIFIER_PART_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/verifier/test_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/search/test_*.cpp)
add_executable(test_verifier_parts ${IVM_VERIFIER_PART_TESTS})
target_compile_options(test_verifier_parts PRIVATE ${IVM_TEST_OPTIONS})
# The writers of a finding are tested there too (test_finding_writer.cpp).
target_link_libraries(test_verifier_parts PRIVATE ivm_test_support ivmotion_report)
target_precompile_headers(test_verifier_parts REUSE_FROM ivm_test_support)
add_test(NAME test_verifier_parts COMMAND test_verifier_parts WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The optimiser's phases, one test file per phase, in one executable.
file(GLOB IVM_OPTIMIZER_PART_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/optimizer/test_*.cpp)
add_executable(test_optimizer_parts ${IVM_OPTIMIZER_PART_TESTS})
target_compile_options(test_optimizer_parts PRIVATE ${IVM_TEST_OPTIONS})
target_link_libraries(test_optimizer_parts PRIVATE ivm_test_support)
target_precompile_headers(test_optimizer_parts REUSE_FROM ivm_test_support)
add_test(NAME test_optimizer_parts COMMAND test_optimizer_parts WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The longest test programs first (ctest runs higher costs first on a clean
# checkout, where it has no timings of its own yet): with two cores, one of
# them starting last would leave the other core idle at the end.
set(IVM_LONG_TESTS
  test_optimize_e2e test_gcode_linuxcnc_frontend test_verify_differential test_soundness3_e2e
  test_gcode_optimize_stretches_e2e test_projections test_gcode_reader test_optimize_quality_e2e test_gcode_emit
  test_interval_mpfr test_fuzz_gcode test_gcode_planner test_parser test_soundness_e2e test_fuzz_law
  test_fuzz_optimize test_gcode_optimize_e2e)
set(IVM_TEST_COST 100)
foreach(t ${IVM_LONG_TESTS})
  if(TEST ${t})
    set_tests_properties(${t} PROPERTIES COST ${IVM_TEST_COST})
    math(EXPR IVM_TEST_COST "${IVM_TEST_COST} - 5")
  endif()
endforeach()
