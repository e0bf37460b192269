find_package(GTest REQUIRED)
include(GoogleTest)

# The reference data (data/reference: collision table, settled beds, LAMMPS force records),
# unpacked into the build tree in the layout the tests and the bench scripts read.
set(RODPULL_REFERENCE_DIR ${CMAKE_BINARY_DIR}/reference)
set(RODPULL_REFERENCE_DIR ${RODPULL_REFERENCE_DIR} PARENT_SCOPE)
file(MAKE_DIRECTORY ${RODPULL_REFERENCE_DIR}/spec ${RODPULL_REFERENCE_DIR}/peer/lammps)
configure_file(${PROJECT_SOURCE_DIR}/data/reference/restitution_reference.csv
               ${RODPULL_REFERENCE_DIR}/spec/restitution_reference.csv COPYONLY)
foreach(f rodforce_small_np1_data.dat rodforce_full_np2_data.dat)
  configure_file(${PROJECT_SOURCE_DIR}/data/reference/${f} ${RODPULL_REFERENCE_DIR}/peer/lammps/${f} COPYONLY)
endforeach()
foreach(bed small full)
  set(gz ${PROJECT_SOURCE_DIR}/data/reference/${bed}_settled.data.gz)
  set(out ${RODPULL_REFERENCE_DIR}/peer/lammps/${bed}_settled.data)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${gz})
  if(NOT EXISTS ${out} OR ${gz} IS_NEWER_THAN ${out})
    execute_process(COMMAND gzip -dc ${gz} OUTPUT_FILE ${out} RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "cannot unpack ${gz}")
    endif()
  endif()
endforeach()

add_library(rodpull_test_support INTERFACE)
target_include_directories(rodpull_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(rodpull_test_support INTERFACE
  RODPULL_SHARED_DIR="${RODPULL_REFERENCE_DIR}"
  RODPULL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RODPULL_BINARY="$<TARGET_FILE:rodpull>")

# One executable per tier; each test case is registered with ctest on its own.
# ctest runs as many tests side by side as there are cores, so each test runs on one thread:
# OpenMP teams of several tests on the same cores spin against each other and a test can run
# hundreds of times slower. The thread-invariance test sets its own team sizes.
function(rodpull_test_tier name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rodpull_engine rodpull_test_support GTest::gtest_main)
  # The packing calibration cache (run/packing_calibration.hpp) of tests stays in the build tree.
  gtest_discover_tests(${name} PROPERTIES LABELS ${label}
                       ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;RODPULL_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache"
                       DISCOVERY_TIMEOUT 60)
endfunction()

rodpull_test_tier(test_physics physics
  physics/test_static_overlap.cpp
  physics/test_collision.cpp
  physics/test_tangential.cpp
  physics/test_rolling.cpp
  physics/test_conservation.cpp
  physics/test_vibration.cpp
  physics/test_gas.cpp)
rodpull_test_tier(test_unit unit
  unit/test_neighbor.cpp
  unit/test_threads.cpp
  unit/test_rod.cpp
  unit/test_lammps_io.cpp
  unit/test_stress.cpp
  unit/test_pressure_field.cpp
  unit/test_lammps_readers.cpp
  unit/test_field_state.cpp
  unit/test_pair_forces.cpp
  unit/test_particle_passes.cpp
  unit/test_lammps_contacts.cpp
  unit/test_reference_stepper.cpp
  unit/test_text_rows.cpp)
target_link_libraries(test_unit PRIVATE rodpull_io rodpull_measure)
add_test(NAME cli.version COMMAND rodpull --version)
set_tests_properties(cli.version PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "rodpull [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit")
rodpull_test_tier(test_analysis analysis
  analysis/test_law.cpp
  analysis/test_steady.cpp
  analysis/test_table.cpp
  analysis/test_fit.cpp
  analysis/test_stationarity.cpp
  analysis/test_cli.cpp)
target_link_libraries(test_analysis PRIVATE rodpull_analysis nlohmann_json::nlohmann_json fmt::fmt)
# The CLI tests run the binary, so it must be built (and current) with the tests.
add_dependencies(test_analysis rodpull)

# Peer tier: rodpull against the installed LAMMPS (lmp). Fails, never skips, when lmp is missing.
rodpull_test_tier(test_peer peer peer/test_peer.cpp peer/test_peer_withdrawal.cpp)
target_link_libraries(test_peer PRIVATE rodpull_io rodpull_analysis nlohmann_json::nlohmann_json HDF5::HDF5)
# The withdrawal peer tests run the CLI (export-lammps, import-lammps, pull).
add_dependencies(test_peer rodpull)
target_compile_definitions(test_peer PRIVATE RODPULL_PEER_WORKDIR="${CMAKE_CURRENT_BINARY_DIR}/peer_runs")

rodpull_test_tier(test_scenario scenario
  scenario/test_bad_input.cpp
  scenario/test_packing.cpp
  scenario/test_experiment.cpp
  scenario/test_sweep.cpp
  scenario/test_jamming.cpp
  scenario/test_lammps_cli.cpp
  scenario/test_resume.cpp
  scenario/test_packing_control.cpp
  scenario/test_tapping.cpp
  scenario/test_gas_preparation.cpp
  scenario/test_bad_beds.cpp)
target_link_libraries(test_scenario PRIVATE rodpull_scenario rodpull_measure rodpull_io nlohmann_json::nlohmann_json fmt::fmt
                      HDF5::HDF5)
add_dependencies(test_scenario rodpull)

# Slow tier, off by default (2-3 minutes on one core): packing targets reached end to end.
# cmake --preset release -DRODPULL_SLOW_TESTS=ON && cmake --build build && ctest --test-dir build -L slow
option(RODPULL_SLOW_TESTS "Build and register the slow tests (label slow)" OFF)
if(RODPULL_SLOW_TESTS)
  rodpull_test_tier(test_slow slow scenario/test_packing_targets.cpp)
  target_link_libraries(test_slow PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
  add_dependencies(test_slow rodpull)
endif()

# One tiny piece of the paper-scale study end to end (validation/paper_scale.sh and its report,
# ~25 s): the study's scripts cannot rot between the long runs.
add_test(NAME validation.paper_scale_smoke
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/validation/paper_scale_smoke.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:rodpull> ${CMAKE_CURRENT_BINARY_DIR}/validation_smoke)
set_tests_properties(validation.paper_scale_smoke PROPERTIES LABELS validation TIMEOUT 300
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive"
                     PASS_REGULAR_EXPRESSION "paper_scale smoke: ok")

# Fault injection (issue 27): a full disk without privileges, by an LD_PRELOAD shim that fails
# every write past a byte budget with ENOSPC (tests/faults/enospc_shim.c; a tmpfs would need
# mount rights that CI does not have). ctest -L faults.
add_library(rodpull_enospc_shim MODULE faults/enospc_shim.c)
target_link_libraries(rodpull_enospc_shim PRIVATE ${CMAKE_DL_LIBS})
add_test(NAME faults.full_disk
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults/full_disk.sh $<TARGET_FILE:rodpull>
                 $<TARGET_FILE:rodpull_enospc_shim> ${CMAKE_CURRENT_BINARY_DIR}/faults_full_disk)
set_tests_properties(faults.full_disk PROPERTIES LABELS faults TIMEOUT 600
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive"
                     PASS_REGULAR_EXPRESSION "full disk: ok")

# The Python package (python/rodpull, docs/python.md) against the program under test: pytest on
# Debian's interpreter, ~15 s. No cache directory is written into the source tree.
add_test(NAME python.package
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests
                 --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python_tests)
set_tests_properties(python.package PROPERTIES LABELS python TIMEOUT 300
                     ENVIRONMENT "RODPULL=$<TARGET_FILE:rodpull>;OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")

# cmake --install, moved, used from elsewhere (docs/cluster.md): ~10 s.
add_test(NAME install.relocatable
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/relocatable.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install_relocatable)
set_tests_properties(install.relocatable PROPERTIES LABELS install TIMEOUT 300
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive" PASS_REGULAR_EXPRESSION "install: ok")

# A bed of the previous state format (2, flat) still withdraws to its run's very bytes (~5 s).
add_test(NAME compat.state_format2
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compat/format2.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:rodpull>
                 ${CMAKE_CURRENT_BINARY_DIR}/compat_format2)
set_tests_properties(compat.state_format2 PROPERTIES LABELS compat TIMEOUT 300
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive" PASS_REGULAR_EXPRESSION "format 2: ok")

# A pull killed at its atomic writes (LD_PRELOAD shim: SIGKILL just before or after the N-th
# rename) resumes to the uninterrupted pull's bytes (tests/faults/kill_at_rename.sh, ~2 min).
add_library(rodpull_kill_shim MODULE faults/kill_shim.c)
target_link_libraries(rodpull_kill_shim PRIVATE ${CMAKE_DL_LIBS})
add_test(NAME faults.kill_at_rename
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults/kill_at_rename.sh $<TARGET_FILE:rodpull>
                 $<TARGET_FILE:rodpull_kill_shim> ${CMAKE_CURRENT_BINARY_DIR}/faults_kill_at_rename)
set_tests_properties(faults.kill_at_rename PROPERTIES LABELS faults TIMEOUT 900
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive" PASS_REGULAR_EXPRESSION "kill at rename: ok")

# Every example scenario is valid as shipped (examples/*.toml but the sweep files).
add_test(NAME examples.scenarios_valid
         COMMAND sh -c "for f in ${PROJECT_SOURCE_DIR}/examples/*.toml; do case $f in *sweep-*) continue;; esac; \
$<TARGET_FILE:rodpull> check \"$f\" >/dev/null || exit 1; echo \"valid: $f\"; done; echo examples ok")
set_tests_properties(examples.scenarios_valid PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "examples ok")

# The run library (src/rodpull/run): the pipeline driven in-process, without the CLI.
rodpull_test_tier(test_run run run/test_columns.cpp run/test_rod_load.cpp)
target_link_libraries(test_run PRIVATE rodpull_run)

# The sources keep the repository's .clang-format (scripts/format.sh rewrites them).
add_test(NAME format.check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(format.check PROPERTIES LABELS format)
