add_executable(bench_simulation simulation_bench.cpp)
target_compile_options(bench_simulation PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(bench_simulation PRIVATE HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    HORMODULAR_BINARY="$<TARGET_FILE:hormodular>")
target_link_libraries(bench_simulation PRIVATE hormodular_core)
add_dependencies(bench_simulation hormodular)
set_target_properties(bench_simulation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_discovery discovery_bench.cpp)
target_compile_options(bench_discovery PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(bench_discovery PRIVATE hormodular_core)
set_target_properties(bench_discovery PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_physics physics_bench.cpp)
target_compile_options(bench_physics PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(bench_physics PRIVATE HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_physics PRIVATE hormodular_core)
set_target_properties(bench_physics PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_concurrent concurrent_bench.cpp)
target_compile_options(bench_concurrent PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(bench_concurrent PRIVATE HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_concurrent PRIVATE hormodular_core)
set_target_properties(bench_concurrent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
