cmake_minimum_required(VERSION 3.25)
project(hormodular VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HORMODULAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HORMODULAR_BUILD_TESTS "Build the test suite" ON)
option(HORMODULAR_BUILD_BENCH "Build the benchmarks" ON)

if(HORMODULAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # Under ASan Eigen switches to its own aligned allocator, which does not match the one libpagmo
  # (built without ASan) used for the same objects; malloc is 16-byte aligned either way.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(tinyxml2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(mujoco 2.2.2 REQUIRED)
find_package(Pagmo 2.18 REQUIRED)
find_package(Boost REQUIRED COMPONENTS serialization)
find_package(MPI COMPONENTS CXX)
find_package(glfw3 3.3 REQUIRED)

# Our own code is warning-free; third-party headers are included as SYSTEM by their imported targets.
# -Wno-restrict, -Wno-stringop-overflow: GCC 12 false positives in libstdc++ at -O3 (GCC bugs 105329, 106199).
set(HORMODULAR_WARNINGS -Wall -Wextra -Werror -Wno-restrict -Wno-stringop-overflow)
if(HORMODULAR_SANITIZE)
  # GCC 12 reports false "maybe uninitialized" in libstdc++ (std::regex, std::function) under -fsanitize.
  list(APPEND HORMODULAR_WARNINGS -Wno-maybe-uninitialized)
endif()

# Servos and boards are data; the ones in hardware/ are compiled in as defaults.
file(READ ${PROJECT_SOURCE_DIR}/hardware/servos/futaba-s3003.json SERVO_FUTABA_S3003)
file(READ ${PROJECT_SOURCE_DIR}/hardware/servos/towerpro-sg90.json SERVO_TOWERPRO_SG90)
file(READ ${PROJECT_SOURCE_DIR}/hardware/boards/skymega.json BOARD_SKYMEGA)
file(READ ${PROJECT_SOURCE_DIR}/hardware/boards/small.json BOARD_SMALL)
configure_file(src/cad/builtin_hardware.cpp.in ${PROJECT_BINARY_DIR}/generated/builtin_hardware.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  hardware/servos/futaba-s3003.json hardware/servos/towerpro-sg90.json hardware/boards/skymega.json hardware/boards/small.json)

add_library(hormodular_core STATIC
  src/cad/hardware.cpp
  src/cad/mesh.cpp
  src/cad/module_cad.cpp
  ${PROJECT_BINARY_DIR}/generated/builtin_hardware.cpp
  src/error.cpp
  src/topology/connector.cpp
  src/topology/orientation.cpp
  src/topology/local_id.cpp
  src/topology/robot_description.cpp
  src/topology/robot_file.cpp
  src/topology/robot_writer.cpp
  src/topology/random_robot.cpp
  src/topology/placement.cpp
  src/topology/wiring.cpp
  src/gait/oscillator.cpp
  src/gait/gait_model.cpp
  src/gait/tables.cpp
  src/gait/text_matrix.cpp
  src/util/files.cpp
  src/util/plots.cpp
  src/gait/genotype.cpp
  src/gait/travelling_wave.cpp
  src/robot/runner.cpp
  src/robot/imu.cpp
  src/robot/scenario.cpp
  src/sim/settings.cpp
  src/sim/mjcf.cpp
  src/sim/mujoco_backend.cpp
  src/sim/render.cpp
  src/sim/scenario_run.cpp
  src/hormones/hormone.cpp
  src/hormones/protocol.cpp
  src/hormones/gait_library.cpp
  src/hormones/module_program.cpp
  src/hormones/thesis_program.cpp
  src/hormones/tree_program.cpp
  src/hormones/hormone_controller.cpp
  src/hormones/keyed_gait.cpp
  src/hormones/threaded_run.cpp
  src/evolve/gait_problem.cpp
  src/evolve/batch_de.cpp
  src/evolve/evaluators.cpp
  src/evolve/evolution.cpp
  src/serial/wire.cpp
  src/serial/serial_backend.cpp
)
target_include_directories(hormodular_core PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular_core PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(hormodular_core PRIVATE tinyxml2::tinyxml2
  PUBLIC mujoco::mujoco nlohmann_json::nlohmann_json Pagmo::pagmo Boost::serialization ${CMAKE_DL_LIBS})
if(MPI_CXX_FOUND)
  target_compile_definitions(hormodular_core PUBLIC HORMODULAR_HAVE_MPI)
  target_link_libraries(hormodular_core PUBLIC MPI::MPI_CXX)
endif()

add_executable(hormodular
  src/cli/main.cpp
  src/cli/cmd_id.cpp
  src/cli/cmd_inspect.cpp
  src/cli/cmd_simulate.cpp
  src/cli/cmd_discover.cpp
  src/cli/cmd_export_mjcf.cpp
  src/cli/cmd_genotype_to_table.cpp
  src/cli/cmd_evolve.cpp
  src/cli/cmd_render.cpp
  src/cli/cmd_plot.cpp
  src/cli/cmd_view.cpp
  src/cli/cmd_drive.cpp
  src/cli/cmd_board.cpp
  src/cli/cmd_generate_robot.cpp
  src/cli/cmd_module_cad.cpp
  src/cli/sim_options.cpp
  src/cli/run_setup.cpp
)
target_include_directories(hormodular PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(hormodular PRIVATE HORMODULAR_VERSION="${PROJECT_VERSION}")
target_link_libraries(hormodular PRIVATE hormodular_core CLI11::CLI11 nlohmann_json::nlohmann_json glfw)
set_target_properties(hormodular PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(HORMODULAR_BUILD_TESTS)
  enable_testing()
endif()

# A test that cannot be built on this machine still shows up in ctest: as skipped, with the reason
# (ctest lists it under "The following tests did not run").
function(hormodular_skipped_test name reason)
  if(HORMODULAR_BUILD_TESTS)
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${reason}")
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "^skipped: ")
  endif()
endfunction()

add_subdirectory(firmware)
add_subdirectory(tools/board)
if(TARGET hormodular_board)
  target_link_libraries(hormodular PRIVATE hormodular_board)
  target_compile_definitions(hormodular PRIVATE HORMODULAR_HAVE_BOARD)
endif()

if(HORMODULAR_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(HORMODULAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
