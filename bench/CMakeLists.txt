find_package(benchmark REQUIRED)
foreach(name bench_core bench_verify)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${IVM_WARNINGS})
  target_compile_definitions(${name} PRIVATE IVM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ivmotion_lib benchmark::benchmark)
endforeach()

# Not a Google Benchmark: the dense pointwise limit that bench/run_optimize_milling.sh
# compares the optimiser's laws with.
add_executable(pointwise_limit pointwise_limit.cpp)
target_compile_options(pointwise_limit PRIVATE ${IVM_WARNINGS})
target_link_libraries(pointwise_limit PRIVATE ivmotion_lib)
