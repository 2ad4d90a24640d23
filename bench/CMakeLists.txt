add_executable(bench_simulation simulation_bench.cpp)
target_compile_options(bench_simulation PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(bench_simulation PRIVATE HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    HORMODULAR_BINARY="$<TARGET_FILE:hormodular>")
target_include_directories(bench_simulation PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bench_simulation PRIVATE hormodular::hormodular)
add_dependencies(bench_simulation hormodular)
set_target_properties(bench_simulation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_discovery discovery_bench.cpp)
target_compile_options(bench_discovery PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(bench_discovery PRIVATE hormodular::hormodular)
set_target_properties(bench_discovery PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_physics physics_bench.cpp)
target_compile_options(bench_physics PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(bench_physics PRIVATE HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_physics PRIVATE hormodular::hormodular)
set_target_properties(bench_physics PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_evaluate evaluate_bench.cpp)
target_compile_options(bench_evaluate PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(bench_evaluate PRIVATE hormodular::evolve)
set_target_properties(bench_evaluate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
