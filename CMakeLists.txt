cmake_minimum_required(VERSION 3.22)
project(ivmotion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IVM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(IVM_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(IVM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IVM_FUZZ "Build the libFuzzer target (needs clang)" OFF)
option(IVM_PCH "Precompile the library's common headers" ON)

# Rigour: directed rounding must not be optimised away, and nothing may
# assume associativity or the absence of NaN/Inf.
set(IVM_RIGOUR_FLAGS -frounding-math -fno-fast-math -ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND IVM_RIGOUR_FLAGS -fsignaling-nans)
endif()
# -Wno-restrict: GCC 12 false positives in std::string concatenation (GCC bug 105329).
set(IVM_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter -Wno-restrict)

if(IVM_SANITIZE)
  # -O1 and line tables only: the sanitizers' reports keep their file:line,
  # and the instrumented build compiles in about half the time of -O2 -g.
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(IVM_CHECK_ROUNDING=1)
endif()

find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)

# ---- the library: core + parser + verifier ----------------------------------
# The LinuxCNC front end's script (gcode/linuxcnc_frontend.py), built into
# the library as a string: the command runs it with Debian's python3, and
# nothing needs installing beside the binary.
file(READ ${PROJECT_SOURCE_DIR}/gcode/linuxcnc_frontend.py IVM_FRONTEND_SCRIPT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/gcode/linuxcnc_frontend.py)
configure_file(${PROJECT_SOURCE_DIR}/gcode/linuxcnc_frontend_script.cpp.in
               ${PROJECT_BINARY_DIR}/generated/linuxcnc_frontend_script.cpp @ONLY)

add_library(ivmotion_lib
  core/interval.cpp
  core/constraint.cpp
  core/elementary.cpp
  core/projections.cpp
  core/format.cpp
  core/dag.cpp
  core/evaluate.cpp
  core/linalg.cpp
  core/problem.cpp
  core/law.cpp
  core/simplify.cpp
  core/derivative.cpp
  parser/grammar.cpp
  parser/ast_builder.cpp
  parser/compiler.cpp
  parser/constants.cpp
  parser/expressions.cpp
  parser/functions.cpp
  parser/constraints.cpp
  parser/units.cpp
  parser/includes.cpp
  parser/source.cpp
  parser/law.cpp
  verifier/model.cpp
  verifier/bounders.cpp
  verifier/contractor.cpp
  verifier/witness.cpp
  verifier/refiner.cpp
  verifier/bisector.cpp
  verifier/decide.cpp
  search/run_control.cpp
  verifier/search.cpp
  verifier/scheduler.cpp
  verifier/report.cpp
  verifier/range.cpp
  verifier/finding.cpp
  verifier/verifier.cpp
  verifier/law.cpp
  optimizer/objective.cpp
  optimizer/admissible.cpp
  optimizer/free_boxes.cpp
  optimizer/steps.cpp
  optimizer/candidates.cpp
  optimizer/planner.cpp
  optimizer/scenarios.cpp
  optimizer/rate_plan.cpp
  optimizer/certify.cpp
  optimizer/lower_bound.cpp
  optimizer/fixed_value.cpp
  optimizer/optimizer.cpp
  gcode/line.cpp
  gcode/interpreter.cpp
  gcode/interpreter_words.cpp
  gcode/interpreter_modes.cpp
  gcode/interpreter_frames.cpp
  gcode/interpreter_offsets.cpp
  gcode/interpreter_motion.cpp
  gcode/interpreter_flow.cpp
  gcode/cycles.cpp
  gcode/reader.cpp
  gcode/linuxcnc_files.cpp
  gcode/timing.cpp
  gcode/linuxcnc_frontend.cpp
  ${PROJECT_BINARY_DIR}/generated/linuxcnc_frontend_script.cpp
  gcode/block_spec.cpp
  gcode/emit.cpp
)
set_target_properties(ivmotion_lib PROPERTIES OUTPUT_NAME ivmotion EXPORT_NAME ivmotion
                      POSITION_INDEPENDENT_CODE ON)
add_library(ivmotion::ivmotion ALIAS ivmotion_lib)
target_include_directories(ivmotion_lib PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/ivmotion>)
target_compile_options(ivmotion_lib PUBLIC ${IVM_RIGOUR_FLAGS} PRIVATE ${IVM_WARNINGS})
target_link_libraries(ivmotion_lib
  PUBLIC Boost::boost Eigen3::Eigen
  PRIVATE fmt::fmt-header-only nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
# The headers nearly every file of the library includes (the interval type with
# Boost.Interval under it, the DAG, the problem), compiled once per build: a small
# file spent most of its compile time on them (0.7 of 1 s), and the library is
# compiled twice in CI (Release and the sanitizers).
if(IVM_PCH)
  target_precompile_headers(ivmotion_lib PRIVATE core/problem.hpp <algorithm> <cmath> <memory> <string> <vector>)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports its known false -Wstringop-overflow and -Warray-bounds inside
    # <string> (std::string concatenation inlined at -O3) once <string> comes from a
    # precompiled header, where it no longer counts as a system header.
    target_compile_options(ivmotion_lib PRIVATE -Wno-stringop-overflow -Wno-array-bounds)
  endif()
endif()
# NLopt's header only: the library is loaded on first use (verifier/refiner.hpp).
target_include_directories(ivmotion_lib PRIVATE $<TARGET_PROPERTY:NLopt::nlopt,INTERFACE_INCLUDE_DIRECTORIES>)

# ---- the writers of a finding ------------------------------------------------
# The text and the JSON of what a run found of a constraint
# (cli/finding_writer.hpp), for every subcommand: a library of their own so
# that the unit tests (test_verifier_parts) link the very code the command
# runs. Position-independent: it goes into the command and the tests alike.
add_library(ivmotion_report STATIC cli/finding_text.cpp cli/finding_json.cpp cli/time_left.cpp)
set_target_properties(ivmotion_report PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(ivmotion_report PRIVATE ${IVM_WARNINGS})
target_link_libraries(ivmotion_report PUBLIC ivmotion_lib fmt::fmt-header-only nlohmann_json::nlohmann_json)

# ---- the command ---------------------------------------------------------------
add_executable(ivmotion_cli
  cli/main.cpp
  cli/check.cpp
  cli/verify.cpp
  cli/optimize.cpp
  cli/output.cpp
  cli/gnuplot.cpp
  cli/plot_verify.cpp
  cli/plot_optimize.cpp
  cli/plot_toolpath.cpp
  cli/gcode.cpp
  cli/gcode_machine.cpp
  cli/gcode_block.cpp
  cli/gcode_optimize.cpp
  cli/gcode_stretches.cpp
)
set_target_properties(ivmotion_cli PROPERTIES OUTPUT_NAME ivmotion)
target_compile_options(ivmotion_cli PRIVATE ${IVM_WARNINGS})
# The command's files share the library's headers, fmt and json: precompiled once
# (each file took 7 to 11 s in Release, 12 to 22 s under the sanitizers).
if(IVM_PCH)
  target_precompile_headers(ivmotion_cli PRIVATE core/problem.hpp <fmt/core.h> <nlohmann/json.hpp>
                            <algorithm> <cmath> <memory> <string> <vector>)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(ivmotion_cli PRIVATE -Wno-stringop-overflow -Wno-array-bounds)  # as for the library
  endif()
endif()
target_compile_definitions(ivmotion_cli PRIVATE IVM_VERSION="${PROJECT_VERSION}")
target_link_libraries(ivmotion_cli PRIVATE ivmotion_lib ivmotion_report CLI11::CLI11 fmt::fmt-header-only
                      nlohmann_json::nlohmann_json)
# Start-up time: every shared library costs the dynamic loader relocations at
# each run (about 1 ms for libstdc++ and libfmt together here, more than the
# solving time of an easy question). fmt is used header-only and the C++
# runtime is linked in; what is left to load is libc, libm and NLopt (C).
# A position-dependent executable also spares the loader the relative
# relocations of every vtable and string table of the binary.
target_link_options(ivmotion_cli PRIVATE -static-libstdc++ -static-libgcc -no-pie)
set_target_properties(ivmotion_cli PROPERTIES POSITION_INDEPENDENT_CODE OFF)

# ---- install with a package config (find_package(ivmotion)) ------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS ivmotion_lib EXPORT ivmotionTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS ivmotion_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core parser search verifier optimizer gcode DESTINATION include/ivmotion FILES_MATCHING PATTERN "*.hpp")
install(EXPORT ivmotionTargets NAMESPACE ivmotion:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ivmotion)
configure_package_config_file(cmake/ivmotionConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ivmotionConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ivmotion)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ivmotionConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ivmotionConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ivmotionConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ivmotion)

if(IVM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IVM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(IVM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
