# hormodular_bench(NAME SOURCE): a benchmark in build/bench/ that sees the source and
# the CLI's paths.
function(hormodular_bench name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${HORMODULAR_WARNINGS})
  target_compile_definitions(${name} PRIVATE HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             HORMODULAR_BINARY="$<TARGET_FILE:hormodular>")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE hormodular::hormodular)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

hormodular_bench(bench_simulation simulation_bench.cpp)
add_dependencies(bench_simulation hormodular)  # it times the CLI too
hormodular_bench(bench_discovery discovery_bench.cpp)
hormodular_bench(bench_physics physics_bench.cpp)
hormodular_bench(bench_evaluate evaluate_bench.cpp)
hormodular_bench(bench_concurrent concurrent_bench.cpp)
