# One library per layer; the link graph enforces the dependency direction of docs/ARCHITECTURE.md:
# core <- contact, neighbor, geometry <- engine <- measure <- scenario <- (analysis, io) <- run <- app
set(RODPULL_INCLUDE_ROOT ${PROJECT_SOURCE_DIR}/src)

add_library(rodpull_core
  core/particles.cpp
  core/log.cpp
  ${RODPULL_VERSION_OUT})
add_dependencies(rodpull_core rodpull_git_version)
target_include_directories(rodpull_core PUBLIC ${RODPULL_INCLUDE_ROOT})
target_link_libraries(rodpull_core PUBLIC rodpull_options)

add_library(rodpull_geometry geometry/rod.cpp geometry/lattice_fill.cpp)
target_link_libraries(rodpull_geometry PUBLIC rodpull_core)

add_library(rodpull_neighbor neighbor/pair_list.cpp)
target_link_libraries(rodpull_neighbor PUBLIC rodpull_core)

add_library(rodpull_engine engine/simulation.cpp engine/simulation_state.cpp engine/fused_forces.cpp
            engine/fused_forces_plan.cpp engine/reference_stepper.cpp engine/settling_bed.cpp engine/pair_forces.cpp
            engine/particle_passes.cpp)
target_link_libraries(rodpull_engine PUBLIC rodpull_neighbor rodpull_geometry)
# The vectorised pair pass must round exactly as the scalar law (no fused multiply-add in any of
# its CPU clones); sqrt must not set errno and selects must not be kept from speculating
# arithmetic for the sake of FP exception flags (nothing reads them), or they cannot be vectorised.
set_source_files_properties(engine/pair_forces.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
# The AVX-512 bodies of the per-particle passes must round as their scalar bodies.
set_source_files_properties(engine/particle_passes.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

# Experiment analysis and the constitutive law (paper §3.1, §4; docs/physics.md §3). It needs
# only core: experimentalists use it without the engine.
add_library(rodpull_analysis
  analysis/csv.cpp
  analysis/steady.cpp
  analysis/law.cpp
  analysis/table.cpp
  analysis/fit.cpp
  analysis/stationarity.cpp)
target_link_libraries(rodpull_analysis PUBLIC rodpull_core PRIVATE GSL::gsl fmt::fmt nlohmann_json::nlohmann_json)

add_library(rodpull_measure measure/packing.cpp measure/stress.cpp measure/pressure_field.cpp
            measure/field_accumulator.cpp)
target_link_libraries(rodpull_measure PUBLIC rodpull_engine GSL::gsl PRIVATE fmt::fmt)

add_library(rodpull_scenario scenario/keys.cpp scenario/scenario.cpp scenario/prepare.cpp scenario/withdraw.cpp
  scenario/packing_control.cpp scenario/tapping.cpp)
target_link_libraries(rodpull_scenario PUBLIC rodpull_measure fmt::fmt PRIVATE tomlplusplus::tomlplusplus)

add_library(rodpull_io io/lammps/data.cpp io/lammps/deck.cpp io/lammps/experiment.cpp io/lammps/dump.cpp io/lammps/contacts.cpp
  io/lammps/log.cpp io/files.cpp io/state_h5.cpp io/dump.cpp io/frames.cpp io/fields_h5.cpp io/fields_vtk.cpp)
target_link_libraries(rodpull_io PUBLIC rodpull_engine rodpull_measure rodpull_scenario fmt::fmt PRIVATE HDF5::HDF5
                      ${HDF5_HL_LIBRARIES})

# Sweeps: many runs as child processes of the CLI (they share nothing but files).
add_library(rodpull_sweep sweep/plan.cpp sweep/runner.cpp sweep/summary.cpp)
target_link_libraries(rodpull_sweep PUBLIC rodpull_scenario rodpull_io nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt tomlplusplus::tomlplusplus)

# The run pipeline: run directories, preparation at a target, the withdrawal loop with its
# checkpoints and resume, results, and the LAMMPS export and import. A library, so that tests
# drive it without a subprocess; app/ keeps only the commands.
add_library(rodpull_run run/run_dir.cpp run/columns.cpp run/result_keys.cpp run/preparation.cpp run/withdrawal_run.cpp run/results.cpp
  run/experiment.cpp run/resume.cpp run/packing_calibration.cpp run/lammps_export.cpp run/lammps_import.cpp)
target_link_libraries(rodpull_run PUBLIC rodpull_scenario rodpull_measure rodpull_io rodpull_analysis
                      nlohmann_json::nlohmann_json fmt::fmt)

add_executable(rodpull
  app/main.cpp
  app/cmd_sweep.cpp
  app/cmd_experiment.cpp
  app/cmd_demo.cpp
  app/cmd_steady.cpp
  app/cmd_law.cpp
  app/cmd_report.cpp
  app/law_fit_inputs.cpp
  app/cmd_lammps.cpp)
target_link_libraries(rodpull PRIVATE rodpull_run rodpull_sweep rodpull_scenario rodpull_measure rodpull_io rodpull_analysis
                      CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
set_target_properties(rodpull PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

