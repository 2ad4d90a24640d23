find_package(GTest REQUIRED)
include(GoogleTest)

function(hormodular_test name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${HORMODULAR_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HORMODULAR_BINARY="$<TARGET_FILE:hormodular>")
  target_link_libraries(${name} PRIVATE hormodular::hormodular GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# What hormodular_missing_dependency_test runs (tests/required_tools.hpp).
add_executable(missing_dependency missing_dependency_main.cpp)
target_compile_options(missing_dependency PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(missing_dependency PRIVATE GTest::gtest)

hormodular_test(topology_tests topology/local_id_test.cpp topology/orientation_test.cpp topology/robot_file_test.cpp
  topology/optional_orientation_test.cpp topology/robot_writer_test.cpp topology/random_robot_test.cpp
  topology/module_overlap_test.cpp topology/body_variation_test.cpp)
hormodular_test(gait_tests gait/oscillator_test.cpp gait/tables_test.cpp gait/cpg_drift_test.cpp gait/module_rule_test.cpp)
add_dependencies(gait_tests hormodular)  # cpg_drift_test runs the CLI
hormodular_test(cli_tests cli/cli_test.cpp cli/objectives_cli_test.cpp cli/waypoints_cli_test.cpp cli/seed_files_test.cpp cli/robot_files_cli_test.cpp cli/readme_test.cpp
  cli/module_firmware_test.cpp cli/shipped_examples_test.cpp cli/missing_tools_test.cpp cli/output_paths_test.cpp
  cli/rule_gait_model_test.cpp)
add_dependencies(cli_tests hormodular)
hormodular_test(hostile_input_tests cli/hostile_input_test.cpp cli/hostile_scenarios_test.cpp
  cli/hostile_limits_test.cpp cli/hostile_rule_files_test.cpp)
add_dependencies(hostile_input_tests hormodular)
# Kinds defined only in test plugins (tests/plugin/): loaded by the CLI, evolve and Python.
foreach(plugin test_kinds clashing_kinds)
  add_library(hormodular_${plugin}_plugin MODULE plugin/${plugin}.cpp)
  target_compile_options(hormodular_${plugin}_plugin PRIVATE ${HORMODULAR_WARNINGS})
  target_compile_features(hormodular_${plugin}_plugin PRIVATE cxx_std_20)
  # Headers only: the symbols come from the program that loads it.
  target_include_directories(hormodular_${plugin}_plugin PRIVATE ${PROJECT_SOURCE_DIR}/include
    $<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>)
endforeach()
hormodular_test(plugin_tests plugin/plugin_test.cpp)
target_compile_definitions(plugin_tests PRIVATE HORMODULAR_TEST_PLUGIN="$<TARGET_FILE:hormodular_test_kinds_plugin>"
  HORMODULAR_CLASHING_PLUGIN="$<TARGET_FILE:hormodular_clashing_kinds_plugin>")
add_dependencies(plugin_tests hormodular hormodular_test_kinds_plugin hormodular_clashing_kinds_plugin)
hormodular_test(file_tests util/files_test.cpp)
hormodular_test(sim_tests sim/simulation_test.cpp sim/random_robot_sim_test.cpp sim/scale_test.cpp sim/module_test.cpp
  sim/scenario_sim_test.cpp sim/terrain_test.cpp sim/contact_parameters_test.cpp
  sim/task_measures_test.cpp)
target_link_libraries(sim_tests PRIVATE PNG::PNG)
add_dependencies(sim_tests hormodular)
hormodular_test(hormone_tests hormones/protocol_test.cpp hormones/isolation_test.cpp hormones/evolved_gaits_test.cpp
  hormones/tree_protocol_test.cpp hormones/reconfiguration_test.cpp hormones/cpg_test.cpp
  hormones/firmware_program_test.cpp hormones/transport_test.cpp hormones/rule_places_test.cpp)
target_link_libraries(hormone_tests PRIVATE hormodular::module_firmware)
hormodular_test(evolve_tests evolve/evolve_test.cpp evolve/protocol_registry_test.cpp evolve/algorithm_registry_test.cpp
  evolve/objectives_test.cpp)
hormodular_test(viz_tests viz/render_test.cpp viz/mesh_render_test.cpp)

add_test(NAME layering_check_fails_on_an_upward_include
         COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering/layering_test.py ${PROJECT_SOURCE_DIR}/tools/check-layering.py
                 ${HORMODULAR_LAYERING_TABLE})

# The firmware's command parser, built for the host.
add_library(hormodular_firmware_parser STATIC ${PROJECT_SOURCE_DIR}/firmware/common/parser.c)
target_link_libraries(hormodular_firmware_parser PUBLIC hormodular::firmware_protocol)
target_compile_options(hormodular_firmware_parser PRIVATE -Wall -Wextra -Werror)
hormodular_test(firmware_tests firmware/parser_test.cpp serial/wire_test.cpp serial/serial_backend_test.cpp)
find_library(HORMODULAR_UTIL_LIBRARY util)  # openpty(); part of libc since glibc 2.34
target_link_libraries(firmware_tests PRIVATE hormodular_firmware_parser)
if(HORMODULAR_UTIL_LIBRARY)
  target_link_libraries(firmware_tests PRIVATE ${HORMODULAR_UTIL_LIBRARY})
endif()

# A short libFuzzer run of the same parser (the long one is bench/fuzz-firmware.sh). The fuzzers
# carry their own sanitizers (clang's), whatever the build: they run in the release build's ctest
# only, not a second time in the sanitizer build's.
find_program(CLANG_FOR_FUZZING NAMES clang-14 clang)
set(HORMODULAR_FUZZ_ELSEWHERE "the fuzzers run (with their own sanitizers) in the release build's ctest")
if(HORMODULAR_SANITIZE)
  hormodular_skipped_test(firmware_parser_fuzz_short "${HORMODULAR_FUZZ_ELSEWHERE}")
elseif(CLANG_FOR_FUZZING)
  add_test(NAME firmware_parser_fuzz_short
           COMMAND ${PROJECT_SOURCE_DIR}/bench/fuzz-firmware.sh 20000)
  set_tests_properties(firmware_parser_fuzz_short PROPERTIES TIMEOUT 300)
else()
  hormodular_missing_dependency_test(firmware_parser_fuzz_short "clang (clang-14, libclang-rt-14-dev) is not installed: no libFuzzer")
endif()

# Short libFuzzer runs of every file parser (the long ones: bench/fuzz-parsers.sh in ./run bench).
find_program(CLANGXX_FOR_FUZZING NAMES clang++-14 clang++)
if(HORMODULAR_SANITIZE)
  hormodular_skipped_test(file_parsers_fuzz_short "${HORMODULAR_FUZZ_ELSEWHERE}")
elseif(CLANGXX_FOR_FUZZING)
  add_test(NAME file_parsers_fuzz_short
           COMMAND ${CMAKE_COMMAND} -E env HORMODULAR_GENERATED_DIR=${PROJECT_BINARY_DIR}/generated
                   HORMODULAR_FUZZ_DIR=${PROJECT_BINARY_DIR}/fuzz ${PROJECT_SOURCE_DIR}/bench/fuzz-parsers.sh 10000)
  set_tests_properties(file_parsers_fuzz_short PROPERTIES TIMEOUT 900)
else()
  hormodular_missing_dependency_test(file_parsers_fuzz_short "clang (clang-14, libclang-rt-14-dev) is not installed: no libFuzzer")
endif()

# Driving the real firmware in emulated boards through the serial backend.
if(TARGET hormodular_board AND HORMODULAR_FIRMWARE_DIR)
  hormodular_test(drive_tests serial/drive_test.cpp serial/second_board_test.cpp)
  target_link_libraries(drive_tests PRIVATE hormodular_firmware_protocol util)
  target_compile_definitions(drive_tests PRIVATE
    HORMODULAR_MASTER_ELF="${HORMODULAR_FIRMWARE_DIR}/hormodular-master.elf"
    HORMODULAR_SLAVE_ELF="${HORMODULAR_FIRMWARE_DIR}/hormodular-slave.elf")
  add_dependencies(drive_tests firmware-master firmware-slave)
elseif(NOT TARGET hormodular_board)
  hormodular_missing_dependency_test(drive_tests "simavr (libsimavr-dev, libelf-dev) is not installed: no emulated board to drive")
else()
  hormodular_missing_dependency_test(drive_tests "avr-gcc (gcc-avr, avr-libc) is not installed: no firmware to drive")
endif()

# The printable module. One ctest entry for the whole binary, so that the modules are generated
# once (gtest_discover_tests would run it once per test); the mesh tests skip themselves, with a
# message, when openscad is missing.
add_executable(cad_tests cad/module_cad_test.cpp)
target_compile_options(cad_tests PRIVATE ${HORMODULAR_WARNINGS})
target_include_directories(cad_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cad_tests PRIVATE
  HORMODULAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HORMODULAR_BINARY="$<TARGET_FILE:hormodular>")
target_link_libraries(cad_tests PRIVATE hormodular::hormodular GTest::gtest_main)
add_dependencies(cad_tests hormodular)
add_test(NAME cad_tests COMMAND cad_tests)
set_tests_properties(cad_tests PROPERTIES TIMEOUT 300)

# The umbrella header compiles alone (built with the tests) and includes every public header.
add_library(umbrella_header_compiles_alone OBJECT package/umbrella_header.cpp)
target_compile_options(umbrella_header_compiles_alone PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(umbrella_header_compiles_alone PRIVATE hormodular::hormodular)
add_test(NAME umbrella_header_includes_every_public_header
         COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/umbrella_header_test.py ${PROJECT_SOURCE_DIR})

# Installing, then using the installed package from C++ (find_package) and from Python. Not under
# the sanitizers: the consumer would need their runtime too.
if(NOT HORMODULAR_SANITIZE)
  add_test(NAME package_installs_and_builds_a_users_project
           COMMAND ${CMAKE_COMMAND} -E env $<$<TARGET_EXISTS:hormodular_python>:PYTHON=${Python_EXECUTABLE}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(package_installs_and_builds_a_users_project PROPERTIES TIMEOUT 600)
  add_test(NAME debian_package_unpacks_and_runs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(debian_package_unpacks_and_runs PROPERTIES TIMEOUT 600)
endif()

# The Python module's tests (pytest), against the build tree's module.
if(TARGET hormodular_python)
  add_test(NAME python_tests
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${HORMODULAR_PYTHON_DIR} HORMODULAR_BINARY=$<TARGET_FILE:hormodular>
                   HORMODULAR_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   HORMODULAR_TEST_PLUGIN=$<TARGET_FILE:hormodular_test_kinds_plugin>
                   ${Python_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_tests PROPERTIES TIMEOUT 900)
elseif(NOT HORMODULAR_BUILD_PYTHON)
  hormodular_skipped_test(python_tests "this build has no Python module (HORMODULAR_BUILD_PYTHON=OFF): tested in the release build")
else()
  hormodular_missing_dependency_test(python_tests "pybind11 or the Python headers (pybind11-dev, python3-dev) are not installed: no Python module to test")
endif()

# The sources follow .clang-format (tools/check-format.sh lists the files that do not).
find_program(CLANG_FORMAT NAMES clang-format-14 clang-format)
if(HORMODULAR_SANITIZE)
  hormodular_skipped_test(sources_are_formatted "the sources are the same in every build: checked in the release build")
elseif(CLANG_FORMAT)
  add_test(NAME sources_are_formatted COMMAND ${PROJECT_SOURCE_DIR}/tools/check-format.sh ${CLANG_FORMAT})
else()
  hormodular_missing_dependency_test(sources_are_formatted "clang-format (clang-format-14) is not installed")
endif()

# No src/ file over 600 lines, no function over 100 lines outside tests/ (tools/check-code-size.py),
# and the check itself fails on a file or function one line too long.
add_test(NAME sources_are_within_size_limits COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-code-size.py
                                                     ${PROJECT_SOURCE_DIR})
add_test(NAME code_size_check_fails_on_a_long_function
         COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/code_size_test.py ${PROJECT_SOURCE_DIR}/tools/check-code-size.py)

# docs/architecture.md names only paths and symbols that exist (tools/check-architecture-doc.py),
# its layering table is the build's, and the check itself fails on a missing path, an unknown symbol,
# a symbol in the wrong file and a stale layering line.
add_test(NAME architecture_doc_names_what_exists
         COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-architecture-doc.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_SOURCE_DIR}/docs/architecture.md ${HORMODULAR_LAYERING_TABLE})
add_test(NAME architecture_doc_check_fails_on_a_missing_path
         COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/architecture_doc_test.py
                 ${PROJECT_SOURCE_DIR}/tools/check-architecture-doc.py)

hormodular_test(study_tests study/statistics_test.cpp study/study_test.cpp study/study_kill_test.cpp
  study/study_bodies_test.cpp)
target_link_libraries(study_tests PRIVATE hormodular_study SQLite::SQLite3)
add_dependencies(study_tests hormodular_evolve_program)

# One emulated MCU per module (simavr) running the module firmware built with gaits/tree.
if(TARGET hormodular_board AND TARGET firmware-module)
  hormodular_test(emulated_module_tests board/emulated_modules_test.cpp)
  target_compile_definitions(emulated_module_tests PRIVATE
    HORMODULAR_MODULE_ELF="${HORMODULAR_FIRMWARE_DIR}/hormodular-module.elf"
    HORMODULAR_MASTER_ELF="${HORMODULAR_FIRMWARE_DIR}/hormodular-master.elf")
  target_link_libraries(emulated_module_tests PRIVATE hormodular_app)
  add_dependencies(emulated_module_tests firmware-module firmware-master hormodular)
else()
  hormodular_missing_dependency_test(emulated_module_tests "simavr or avr-gcc is not installed: no emulated modules")
endif()

# What export-mjcf writes, stepped in MuJoCo 2.2.2 and in today's MuJoCo (@mujoco/mujoco under node,
# installed by ./run deps in tests/node): the same contacts in both.
add_executable(contact_report export/contact_report.cpp)
target_compile_options(contact_report PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(contact_report PRIVATE mujoco::mujoco)
foreach(mujoco 2.2.2 current)
  add_test(NAME exported_models_step_in_mujoco_${mujoco}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/export/exported_models_test.sh ${mujoco} $<TARGET_FILE:hormodular>
                   $<TARGET_FILE:contact_report>)
  set_tests_properties(exported_models_step_in_mujoco_${mujoco} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()
hormodular_test(rule_evolution_tests rules/rule_evolution_test.cpp)
target_link_libraries(rule_evolution_tests PRIVATE hormodular_rules)
add_dependencies(rule_evolution_tests hormodular hormodular_evolve_program)
hormodular_test(body_evolution_tests bodies/body_evolution_test.cpp)
target_link_libraries(body_evolution_tests PRIVATE hormodular_bodies)
add_dependencies(body_evolution_tests hormodular hormodular_evolve_program)
hormodular_test(rule_mpi_tests rules/rule_mpi_test.cpp)
target_link_libraries(rule_mpi_tests PRIVATE hormodular_rules)
add_dependencies(rule_mpi_tests hormodular hormodular_evolve_program)
