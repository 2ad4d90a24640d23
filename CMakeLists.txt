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
find_package(PNG REQUIRED)
find_package(SQLite3 REQUIRED)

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
file(READ ${PROJECT_SOURCE_DIR}/hardware/modules.json HARDWARE_MODULES)
configure_file(src/cad/builtin_hardware.cpp.in ${PROJECT_BINARY_DIR}/generated/builtin_hardware.cpp @ONLY)
# The default gait's rule (docs/gaits.md "A learned rule"), compiled in.
file(READ ${PROJECT_SOURCE_DIR}/gaits/default-rule.txt SHIPPED_RULE)
configure_file(src/gait/shipped_rule.cpp.in ${PROJECT_BINARY_DIR}/generated/shipped_rule.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS gaits/default-rule.txt
  hardware/servos/futaba-s3003.json hardware/servos/towerpro-sg90.json hardware/boards/skymega.json hardware/boards/small.json
  hardware/modules.json)

# The packages are the architecture (docs/architecture.md): each one a library that links only the
# packages below it, listed in DEPENDS. tools/check-layering.py (run by every build) fails the build
# when a file includes a header of a package that is not below its own.
include(GNUInstallDirs)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the Python module links the same static libraries
set(HORMODULAR_LAYERING_TABLE ${PROJECT_BINARY_DIR}/layering.txt)
file(WRITE ${HORMODULAR_LAYERING_TABLE} "")

# hormodular_package(NAME SOURCES … [DEPENDS packages…] [PUBLIC libs…] [PRIVATE libs…]
#                    [OWNS path prefixes…]) — OWNS: the source and header path prefixes of this
# package, for the layering check (default: src/NAME/ and include/hormodular/NAME/).
function(hormodular_package name)
  cmake_parse_arguments(P "" "" "SOURCES;DEPENDS;PUBLIC;PRIVATE;OWNS" ${ARGN})
  add_library(hormodular_${name} STATIC ${P_SOURCES})
  add_library(hormodular::${name} ALIAS hormodular_${name})
  set_target_properties(hormodular_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(hormodular_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_features(hormodular_${name} PUBLIC cxx_std_20)
  target_compile_options(hormodular_${name} PRIVATE ${HORMODULAR_WARNINGS})
  foreach(dep IN LISTS P_DEPENDS)
    target_link_libraries(hormodular_${name} PUBLIC hormodular_${dep})
  endforeach()
  target_link_libraries(hormodular_${name} PUBLIC ${P_PUBLIC} PRIVATE ${P_PRIVATE})
  if(NOT P_OWNS)
    set(P_OWNS src/${name}/ include/hormodular/${name}/)
  endif()
  list(JOIN P_OWNS "," owns)
  list(JOIN P_DEPENDS "," depends)
  file(APPEND ${HORMODULAR_LAYERING_TABLE} "${name} owns=${owns} depends=${depends}\n")
  set_property(GLOBAL APPEND PROPERTY HORMODULAR_PACKAGES hormodular_${name})
endfunction()

hormodular_package(core
  SOURCES src/error.cpp src/util/files.cpp src/util/numbers.cpp src/util/json_input.cpp src/util/portable_random.cpp
          src/util/registry.cpp src/util/plugins.cpp
  PUBLIC nlohmann_json::nlohmann_json PRIVATE ${CMAKE_DL_LIBS}
  OWNS src/error.cpp src/util/files.cpp src/util/numbers.cpp src/util/json_input.cpp src/util/json_input.hpp src/util/portable_random.cpp
       src/util/registry.cpp src/util/plugins.cpp
       include/hormodular/error.hpp include/hormodular/files.hpp include/hormodular/numbers.hpp
       include/hormodular/portable_random.hpp include/hormodular/registry.hpp include/hormodular/plugins.hpp)
hormodular_package(topology
  SOURCES src/topology/connector.cpp src/topology/orientation.cpp src/topology/local_id.cpp
          src/topology/robot_description.cpp src/topology/robot_file.cpp src/topology/robot_writer.cpp
          src/topology/random_robot.cpp src/topology/placement.cpp src/topology/wiring.cpp
          src/topology/module_overlap.cpp src/topology/body_variation.cpp
  DEPENDS core PRIVATE tinyxml2::tinyxml2)
hormodular_package(cad
  SOURCES src/cad/hardware.cpp src/cad/mesh.cpp src/cad/module_cad.cpp src/cad/module_catalogue.cpp src/cad/openscad.cpp
          src/cad/module_meshes.cpp ${PROJECT_BINARY_DIR}/generated/builtin_hardware.cpp
  DEPENDS topology PRIVATE nlohmann_json::nlohmann_json)
hormodular_package(gait
  SOURCES src/gait/oscillator.cpp src/gait/gait_model.cpp src/gait/cpg.cpp src/gait/tables.cpp src/gait/text_matrix.cpp
          src/gait/genotype.cpp src/gait/genotype_bounds.cpp src/gait/travelling_wave.cpp src/gait/module_rule.cpp
          src/gait/rule_places.cpp
          ${PROJECT_BINARY_DIR}/generated/shipped_rule.cpp
  DEPENDS topology)
hormodular_package(robot
  SOURCES src/robot/runner.cpp src/robot/imu.cpp src/robot/scenario.cpp src/robot/fitness.cpp
  DEPENDS gait)
# The module firmware's C sources (firmware/module/) built for the host: `--program firmware` runs
# them in every simulated module; avr-gcc builds the same files for a module's own MCU.
add_library(hormodular_module_firmware STATIC firmware/module/frame.c firmware/module/module.c)
add_library(hormodular::module_firmware ALIAS hormodular_module_firmware)
set_target_properties(hormodular_module_firmware PROPERTIES EXPORT_NAME module_firmware C_STANDARD 11)
target_include_directories(hormodular_module_firmware PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/firmware/module>)
target_compile_options(hormodular_module_firmware PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(hormodular_module_firmware PRIVATE m)
set_property(GLOBAL APPEND PROPERTY HORMODULAR_PACKAGES hormodular_module_firmware)
hormodular_package(hormones
  SOURCES src/hormones/hormone.cpp src/hormones/protocol.cpp src/hormones/protocols.cpp src/hormones/gait_library.cpp
          src/hormones/module_program.cpp src/hormones/thesis_program.cpp src/hormones/tree_program.cpp
          src/hormones/hormone_controller.cpp src/hormones/hormone_links.cpp src/hormones/concurrent_transport.cpp src/hormones/protocol_outcome.cpp src/hormones/keyed_gait.cpp src/hormones/threaded_run.cpp
          src/hormones/hormone_frames.cpp src/hormones/firmware_program.cpp
  DEPENDS robot PRIVATE hormodular_module_firmware)
hormodular_package(sim
  SOURCES src/sim/settings.cpp src/sim/mjcf.cpp src/sim/mjcf_sections.cpp src/sim/mujoco_backend.cpp src/sim/simulation_pool.cpp
          src/sim/scenario_run.cpp src/sim/scenario_recording.cpp src/sim/terrain.cpp src/sim/terrain_kinds.cpp
          src/sim/heightmap_file.cpp
  DEPENDS hormones cad PUBLIC mujoco::mujoco PRIVATE nlohmann_json::nlohmann_json PNG::PNG)
# The firmware's wire protocol, shared by the AVR firmware, the serial backend and the emulator.
add_library(hormodular_firmware_protocol INTERFACE)
add_library(hormodular::firmware_protocol ALIAS hormodular_firmware_protocol)
set_target_properties(hormodular_firmware_protocol PROPERTIES EXPORT_NAME firmware_protocol)
target_include_directories(hormodular_firmware_protocol INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/firmware/common> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hormodular/firmware>)
set_property(GLOBAL APPEND PROPERTY HORMODULAR_PACKAGES hormodular_firmware_protocol)
hormodular_package(serial
  SOURCES src/serial/wire.cpp src/serial/serial_backend.cpp
  DEPENDS robot PRIVATE hormodular_firmware_protocol)
hormodular_package(evolve
  SOURCES src/evolve/gait_problem.cpp src/evolve/batch_de.cpp src/evolve/evaluators.cpp src/evolve/mpi.cpp src/evolve/algorithms.cpp
          src/evolve/run_folder.cpp src/evolve/evolution.cpp src/evolve/pareto_front.cpp
  DEPENDS hormones sim PUBLIC Pagmo::pagmo Boost::serialization PRIVATE nlohmann_json::nlohmann_json)
if(MPI_CXX_FOUND)
  target_compile_definitions(hormodular_evolve PRIVATE HORMODULAR_HAVE_MPI)
  target_link_libraries(hormodular_evolve PRIVATE MPI::MPI_CXX)
endif()
hormodular_package(viz
  SOURCES src/viz/render.cpp src/viz/gl_context.cpp src/viz/scene.cpp src/viz/video.cpp src/viz/plots.cpp
  DEPENDS sim PRIVATE ${CMAKE_DL_LIBS})

# The CLI: `hormodular` and, for `hormodular evolve`, `hormodular-evolve` (which hormodular execs),
# so that no other subcommand loads pagmo and MPI.
add_library(hormodular_cli_common STATIC src/cli/cli_main.cpp src/cli/run_options.cpp src/cli/mesh_options.cpp)
target_include_directories(hormodular_cli_common PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular_cli_common PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(hormodular_cli_common PRIVATE HORMODULAR_VERSION="${PROJECT_VERSION}")
target_link_libraries(hormodular_cli_common PUBLIC hormodular_app CLI11::CLI11)
add_executable(hormodular
  src/cli/main.cpp
  src/cli/cmd_id.cpp
  src/cli/cmd_inspect.cpp
  src/cli/cmd_simulate.cpp
  src/cli/cmd_discover.cpp
  src/cli/cmd_export_mjcf.cpp
  src/cli/cmd_genotype_to_table.cpp
  src/cli/cmd_render.cpp
  src/cli/cmd_plot.cpp
  src/cli/cmd_view.cpp
  src/cli/cmd_drive.cpp
  src/cli/cmd_board.cpp
  src/cli/cmd_generate_robot.cpp
  src/cli/cmd_module_cad.cpp
  src/cli/cmd_module_firmware.cpp
)
# The SQLite RAII layer (src/sqlite/): a connection, statements, transactions, for the study's and
# the body evolution's databases.
add_library(hormodular_sqlite STATIC src/sqlite/sqlite.cpp)
target_include_directories(hormodular_sqlite PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular_sqlite PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(hormodular_sqlite PUBLIC hormodular_core PRIVATE SQLite::SQLite3)
# What an evolution is asked to do (EvolveRequest → EvolutionConfig), for the CLI's evolve and
# Python's alike: above the application layer, which must not link evolution.
add_library(hormodular_evolve_request STATIC src/evolve_request/evolve_request.cpp)
target_include_directories(hormodular_evolve_request PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular_evolve_request PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(hormodular_evolve_request PUBLIC hormodular_app hormodular_evolve)
# Body evolution (src/bodies/): bodies and their gaits together, above evolution, in a database of
# the study's kind.
add_library(hormodular_bodies STATIC src/bodies/body_config.cpp src/bodies/body_gait.cpp src/bodies/body_database.cpp
  src/bodies/body_evolution.cpp src/bodies/body_report.cpp src/bodies/body_mpi.cpp)
target_include_directories(hormodular_bodies PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular_bodies PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(hormodular_bodies PUBLIC hormodular_app hormodular_evolve hormodular_sqlite)
if(MPI_CXX_FOUND)
  target_compile_definitions(hormodular_bodies PRIVATE HORMODULAR_HAVE_MPI)
  target_link_libraries(hormodular_bodies PRIVATE MPI::MPI_CXX)
endif()
# Rule training (src/rules/): one module rule over many bodies, above evolution.
add_library(hormodular_rules STATIC src/rules/rule_config.cpp src/rules/rule_evolution.cpp src/rules/rule_mpi.cpp)
target_include_directories(hormodular_rules PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular_rules PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(hormodular_rules PUBLIC hormodular_app hormodular_evolve)
if(MPI_CXX_FOUND)
  target_compile_definitions(hormodular_rules PRIVATE HORMODULAR_HAVE_MPI)
  target_link_libraries(hormodular_rules PRIVATE MPI::MPI_CXX)
endif()
# Studies: a grid of evolution runs in one SQLite database (src/study/), above the application layer,
# evolution and body evolution (a study's cell may be a body-evolution run).
add_library(hormodular_study STATIC src/study/statistics.cpp src/study/study_definition.cpp
  src/study/study_database.cpp src/study/study_runner.cpp src/study/study_report.cpp)
target_include_directories(hormodular_study PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hormodular_study PRIVATE ${HORMODULAR_WARNINGS})
target_compile_definitions(hormodular_study PRIVATE HORMODULAR_VERSION="${PROJECT_VERSION}")
target_link_libraries(hormodular_study PUBLIC hormodular_app hormodular_evolve hormodular_sqlite hormodular_bodies)
add_executable(hormodular_evolve_program src/cli/evolve_main.cpp src/cli/cmd_evolve.cpp src/cli/cmd_study.cpp
  src/cli/cmd_evolve_body.cpp src/cli/cmd_evolve_rule.cpp)
set_target_properties(hormodular_evolve_program PROPERTIES OUTPUT_NAME hormodular-evolve)
foreach(program hormodular hormodular_evolve_program)
  target_include_directories(${program} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${program} PRIVATE ${HORMODULAR_WARNINGS})
  target_compile_definitions(${program} PRIVATE HORMODULAR_VERSION="${PROJECT_VERSION}")
  # Plugins (hormodular/plugins.hpp) resolve the library's symbols against the program.
  set_target_properties(${program} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} ENABLE_EXPORTS ON)
endforeach()
target_link_libraries(hormodular PRIVATE hormodular_cli_common glfw)
target_link_libraries(hormodular_evolve_program PRIVATE hormodular_cli_common hormodular_evolve_request hormodular_study
  hormodular_bodies hormodular_rules)
add_dependencies(hormodular hormodular_evolve_program)  # `hormodular evolve` needs it beside it
# The man page, from the program's own --help texts.
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/hormodular.1
  COMMAND ${PROJECT_SOURCE_DIR}/tools/make-manpage.sh $<TARGET_FILE:hormodular> ${PROJECT_VERSION} ${PROJECT_BINARY_DIR}/hormodular.1
  DEPENDS hormodular hormodular_evolve_program ${PROJECT_SOURCE_DIR}/tools/make-manpage.sh
  COMMENT "Writing the man page hormodular.1" VERBATIM)
add_custom_target(manpage ALL DEPENDS ${PROJECT_BINARY_DIR}/hormodular.1)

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
# A test this build cannot make because something `./run deps` installs is missing: skipped with the
# reason, or failed when HORMODULAR_REQUIRE_ALL=1 (CI sets it; tests/required_tools.hpp has the rule).
# A test that runs in another build by design is a hormodular_skipped_test.
function(hormodular_missing_dependency_test name reason)
  if(HORMODULAR_BUILD_TESTS)
    add_test(NAME ${name} COMMAND missing_dependency "${reason}")  # built in tests/
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "^skipped: ")
  endif()
endfunction()

add_subdirectory(firmware)
set(HORMODULAR_SIMAVR_FROM_PKG_CONFIG OFF)
add_subdirectory(src/board)
if(TARGET hormodular_board)
  target_compile_definitions(hormodular PRIVATE HORMODULAR_HAVE_BOARD)
endif()

# The umbrella: every package.
get_property(HORMODULAR_PACKAGES GLOBAL PROPERTY HORMODULAR_PACKAGES)
add_library(hormodular_all INTERFACE)
add_library(hormodular::hormodular ALIAS hormodular_all)
set_target_properties(hormodular_all PROPERTIES EXPORT_NAME hormodular)
target_link_libraries(hormodular_all INTERFACE ${HORMODULAR_PACKAGES})

# The application layer links every package but evolution (the Python module adds it).
set(HORMODULAR_APP_PACKAGES ${HORMODULAR_PACKAGES})
list(REMOVE_ITEM HORMODULAR_APP_PACKAGES hormodular_evolve)
add_library(hormodular_app STATIC
  src/app/run_request.cpp src/app/stopwatch.cpp src/app/run_setup.cpp src/app/simulation_run.cpp src/app/discovery.cpp src/app/robot_json.cpp
  src/app/render_run.cpp src/app/module_emulation.cpp src/app/waypoints.cpp)
target_include_directories(hormodular_app PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(hormodular_app PRIVATE HORMODULAR_FIRMWARE_SOURCE_DIR="${PROJECT_SOURCE_DIR}/firmware"
  $<$<TARGET_EXISTS:hormodular_board>:HORMODULAR_HAVE_BOARD>)
target_compile_options(hormodular_app PRIVATE ${HORMODULAR_WARNINGS})
target_link_libraries(hormodular_app PUBLIC ${HORMODULAR_APP_PACKAGES} nlohmann_json::nlohmann_json)

# The application layer sits on every package but evolution; the CLI and the Python module on it
# and on evolution, and neither on the other.
string(REPLACE "hormodular_" "" HORMODULAR_APP_PACKAGE_NAMES "${HORMODULAR_APP_PACKAGES}")
list(JOIN HORMODULAR_APP_PACKAGE_NAMES "," app_packages)
file(APPEND ${HORMODULAR_LAYERING_TABLE} "app owns=src/app/ depends=${app_packages}\n")
file(APPEND ${HORMODULAR_LAYERING_TABLE} "sqlite owns=src/sqlite/ depends=core\n")
file(APPEND ${HORMODULAR_LAYERING_TABLE} "bodies owns=src/bodies/ depends=app,evolve,sqlite\n")
file(APPEND ${HORMODULAR_LAYERING_TABLE} "rules owns=src/rules/ depends=app,evolve\n")
file(APPEND ${HORMODULAR_LAYERING_TABLE} "study owns=src/study/ depends=app,evolve,sqlite,bodies\n")
file(APPEND ${HORMODULAR_LAYERING_TABLE} "evolve_request owns=src/evolve_request/ depends=app,evolve\n")
file(APPEND ${HORMODULAR_LAYERING_TABLE} "cli owns=src/cli/ depends=app,evolve,sqlite,bodies,rules,study,evolve_request\n")
file(APPEND ${HORMODULAR_LAYERING_TABLE} "python owns=src/python/ depends=app,evolve,sqlite,bodies,rules,study,evolve_request\n")
# The system's Python (Debian's numpy, pytest and pybind11 are built for it), not one first on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python COMPONENTS Interpreter Development.Module)
if(Python_Interpreter_FOUND)
  file(GLOB_RECURSE HORMODULAR_ALL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.hpp
       ${PROJECT_SOURCE_DIR}/include/*.hpp)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/layering.ok
    COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-layering.py ${PROJECT_SOURCE_DIR} ${HORMODULAR_LAYERING_TABLE}
    COMMAND ${CMAKE_COMMAND} -E touch ${PROJECT_BINARY_DIR}/layering.ok
    DEPENDS ${PROJECT_SOURCE_DIR}/tools/check-layering.py ${HORMODULAR_LAYERING_TABLE} ${HORMODULAR_ALL_SOURCES}
    COMMENT "Checking that no package includes a package above it"
    VERBATIM)
  add_custom_target(check_layering ALL DEPENDS ${PROJECT_BINARY_DIR}/layering.ok)
  add_dependencies(hormodular check_layering)
endif()

# The Python module: build/python/hormodular (PYTHONPATH=build/python), installed into the
# interpreter's dist-packages under the prefix.
option(HORMODULAR_BUILD_PYTHON "Build the Python module (pybind11)" ON)
set(HORMODULAR_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
if(HORMODULAR_BUILD_PYTHON AND Python_Development.Module_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
if(pybind11_FOUND)
  # One file per concern, python/core.hpp what they share; module.cpp binds them.
  pybind11_add_module(hormodular_python MODULE NO_EXTRAS
    src/python/module.cpp src/python/values_and_errors.cpp src/python/interrupts.cpp src/python/robots.cpp
    src/python/settings.cpp src/python/controllers_and_programs.cpp src/python/requests.cpp
    src/python/simulation.cpp src/python/batches_and_evolution.cpp src/python/hormones.cpp)
  set_target_properties(hormodular_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${HORMODULAR_PYTHON_DIR}/hormodular)
  target_compile_options(hormodular_python PRIVATE ${HORMODULAR_WARNINGS})
  target_sources(hormodular_python PRIVATE src/python/study_bindings.cpp)  # hormodular.study, load_genotype
  target_sources(hormodular_python PRIVATE src/python/bodies_bindings.cpp)  # hormodular.evolve_body
  target_sources(hormodular_python PRIVATE src/python/rules_bindings.cpp)  # hormodular.evolve_rule, Rule
  target_link_libraries(hormodular_python PRIVATE hormodular_rules)
  target_sources(hormodular_python PRIVATE src/python/registry_bindings.cpp)  # names, help, plugins
  target_link_libraries(hormodular_python PRIVATE hormodular_study hormodular_bodies)
  target_compile_definitions(hormodular_python PRIVATE HORMODULAR_VERSION="${PROJECT_VERSION}")
  target_link_libraries(hormodular_python PRIVATE hormodular_app hormodular_evolve_request)
  # The package's Python files beside the module, copied whenever they change.
  set(HORMODULAR_PYTHON_FILES __init__.py __init__.pyi py.typed _values.py robots.py settings.py reports.py programs.py
      registries.py
      runs.py simulation.py genotypes.py evolution.py studies.py bodies.py rules.py)
  set(copied)
  foreach(file IN LISTS HORMODULAR_PYTHON_FILES)
    add_custom_command(OUTPUT ${HORMODULAR_PYTHON_DIR}/hormodular/${file}
      COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/src/python/hormodular/${file}
              ${HORMODULAR_PYTHON_DIR}/hormodular/${file}
      DEPENDS ${PROJECT_SOURCE_DIR}/src/python/hormodular/${file} VERBATIM)
    list(APPEND copied ${HORMODULAR_PYTHON_DIR}/hormodular/${file})
  endforeach()
  add_custom_target(hormodular_python_files ALL DEPENDS ${copied})
  add_dependencies(hormodular_python hormodular_python_files)
  set(HORMODULAR_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
      CACHE STRING "Where the Python package goes, under the install prefix")
  install(TARGETS hormodular_python LIBRARY DESTINATION ${HORMODULAR_PYTHON_INSTALL_DIR}/hormodular)
  list(TRANSFORM HORMODULAR_PYTHON_FILES PREPEND src/python/hormodular/)
  install(FILES ${HORMODULAR_PYTHON_FILES} DESTINATION ${HORMODULAR_PYTHON_INSTALL_DIR}/hormodular)
else()
  message(STATUS "pybind11 or the Python headers not found: no Python module (./run deps installs pybind11-dev python3-dev)")
endif()

if(HORMODULAR_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(HORMODULAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- Install: the CLI, the libraries and their headers, the data, the CMake package, the manual.
include(CMakePackageConfigHelpers)
set(HORMODULAR_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/hormodular)
set(HORMODULAR_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/hormodular)
install(TARGETS hormodular RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS hormodular_evolve_program RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/hormodular)
install(FILES ${PROJECT_BINARY_DIR}/hormodular.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
set(HORMODULAR_EXPORTED ${HORMODULAR_PACKAGES} hormodular_all)
if(TARGET hormodular_simavr)
  list(APPEND HORMODULAR_EXPORTED hormodular_simavr)
endif()
install(TARGETS ${HORMODULAR_EXPORTED} EXPORT hormodularTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/hormodular DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES firmware/common/protocol.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hormodular/firmware)
install(DIRECTORY robots gaits hardware studies DESTINATION ${HORMODULAR_INSTALL_DATADIR})
install(EXPORT hormodularTargets NAMESPACE hormodular:: DESTINATION ${HORMODULAR_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/hormodularConfig.cmake.in ${PROJECT_BINARY_DIR}/hormodularConfig.cmake
  INSTALL_DESTINATION ${HORMODULAR_INSTALL_CMAKEDIR} PATH_VARS HORMODULAR_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hormodularConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hormodularConfig.cmake ${PROJECT_BINARY_DIR}/hormodularConfigVersion.cmake
        DESTINATION ${HORMODULAR_INSTALL_CMAKEDIR})

# ---- The Debian package (`./run package`): what `cmake --install` puts under /usr, with Depends
# worked out by dpkg-shlibdeps from the libraries the programs and the Python module link.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME hormodular)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Hormodular developers <hormodular@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "modular-robot locomotion: digital hormones, evolved gaits, MuJoCo")
set(CPACK_PACKAGE_DESCRIPTION "Hormodular evolves gaits of modular robots in MuJoCo, runs a distributed digital-hormone
 controller in which identical modules discover where they sit and which robot they are part of,
 and drives the real robot through its control board. The command-line tool, the firmware images,
 the robots and gaits, the C++ libraries (find_package(hormodular)) and the Python module.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_LICENSE GPL-3.0-or-later)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# What the programs run rather than link: ffmpeg (videos), the Mesa drivers (offscreen OpenGL),
# Python and numpy for the module.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.11), python3-numpy, ffmpeg, libegl-mesa0, libgl1-mesa-dri")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox, openmpi-bin, openscad, admesh")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-pandas")  # StudyTables.to_pandas(); import hormodular needs none
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)  # xz takes minutes over the static libraries
include(CPack)
