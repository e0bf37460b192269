# Benchmarks (issue 7). Executables land in the build root beside rodpull.
add_executable(rodpull_pull_bench cases/pull_bench.cpp)
target_link_libraries(rodpull_pull_bench PRIVATE rodpull_io)
set_target_properties(rodpull_pull_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The Highway trial (issue 26; bench/ENGINE.md, "Highway"): built where libhwy-dev is installed.
find_package(hwy QUIET)
if(hwy_FOUND)
  add_executable(rodpull_hwy_drift_bench cases/hwy_drift_bench.cpp)
  target_include_directories(rodpull_hwy_drift_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cases)
  target_link_libraries(rodpull_hwy_drift_bench PRIVATE rodpull_engine hwy::hwy)
  # Rounded as the engine's passes: no multiply-add contraction in any target's copy.
  target_compile_options(rodpull_hwy_drift_bench PRIVATE -ffp-contract=off)
  set_target_properties(rodpull_hwy_drift_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# Smoke run of the side-by-side script (a few hundred steps on the small bed) so it cannot rot.
# Never a performance gate: it only checks that both engines run and the table is written.
if(RODPULL_TESTS)
  add_test(NAME bench.pull_smoke
           COMMAND ${CMAKE_COMMAND} -E env RODPULL_BUILD_DIR=${CMAKE_BINARY_DIR}
                   RODPULL_SHARED=${RODPULL_REFERENCE_DIR}
                   OUT=${CMAKE_BINARY_DIR}/bench_smoke/pull_small.md
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_pull_bench.sh small 300 1)
  set_tests_properties(bench.pull_smoke PROPERTIES LABELS bench TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "rows \\+ field frames \\+ checkpoints(.|\n)*Fw_max_rel_dev")
  # The default scenario's bed: prepared, exported as a data file and pulled by all three engines
  # (1 thread and rank, a few hundred steps).
  add_test(NAME bench.pull_default_smoke
           COMMAND ${CMAKE_COMMAND} -E env RODPULL_BUILD_DIR=${CMAKE_BINARY_DIR}
                   RODPULL_CACHE_DIR=${CMAKE_BINARY_DIR}/bench_smoke/cache NPS=1
                   OUT=${CMAKE_BINARY_DIR}/bench_smoke/pull_default.md
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_pull_bench.sh default 300 1)
  set_tests_properties(bench.pull_default_smoke PROPERTIES LABELS bench TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "\\| 1 \\| bare engine \\| 0.02 d \\|[^\n]*\\| 0.02 d \\(equal\\)(.|\n)*\\| 1 \\| 0.02 d \\| [0-9.]+ M \\| [0-9.]+ M")
  # The same for the A/B script: one repeat of the build against itself.
  add_test(NAME bench.ab_solo_smoke
           COMMAND ${CMAKE_COMMAND} -E env RODPULL_SHARED=${RODPULL_REFERENCE_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_ab_solo.sh small 100 1 1
                   $<TARGET_FILE:rodpull_pull_bench> $<TARGET_FILE:rodpull_pull_bench>)
  set_tests_properties(bench.ab_solo_smoke PROPERTIES LABELS bench TIMEOUT 120
                       PASS_REGULAR_EXPRESSION "B/A median [0-9.]+, geometric mean")
  # And for the scaling script: the small bed once and stacked twice, two turns, a few steps.
  add_test(NAME bench.scaling_smoke
           COMMAND ${CMAKE_COMMAND} -E env RODPULL_BUILD_DIR=${CMAKE_BINARY_DIR}
                   RODPULL_SHARED=${RODPULL_REFERENCE_DIR} PS=1e5 REPS=2
                   OUT=${CMAKE_BINARY_DIR}/bench_smoke/scaling.md
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_scaling_bench.sh 1 2)
  set_tests_properties(bench.scaling_smoke PROPERTIES LABELS bench TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "\\| 2 \\| 7,882 \\|")
  # And for the one command of a whole round: the small bed only, a few steps, no profiles
  # (LAMMPS's scaling on the bed and a stack of two included; the preparation bench on a 12 mm
  # bed at one target);
  # then the same again, which must refuse to overwrite the first run's tables.
  set(all_dir ${CMAKE_BINARY_DIR}/bench_smoke/all)
  add_test(NAME bench.run_all_smoke
           COMMAND sh -c "rm -rf \"$0\" && \"$1\" && ! \"$1\" && ls \"$0\" && echo run_all refused to overwrite"
                   ${all_dir} ${CMAKE_CURRENT_SOURCE_DIR}/run_all.sh)
  set_tests_properties(bench.run_all_smoke PROPERTIES LABELS bench TIMEOUT 300
                       ENVIRONMENT "RODPULL_BUILD_DIR=${CMAKE_BINARY_DIR};RODPULL_SHARED=${RODPULL_REFERENCE_DIR};RESULTS=${all_dir};BEDS=small;SMALL_STEPS=300;SMALL_REPS=1;SCALING_REPS=1;COPIES=1 2;PS=1e5;LAMMPS_SCALING_PS=1e5;LAMMPS_SCALING_REPS=1;PROFILES=0;EXPORT_STEPS=300;EXPORT_REPS=1;PREPARE_TARGETS=0.60;PREPARE_SET=--set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set rod.depth_m=0.008 --set rod.above_m=0.004"
                       PASS_REGULAR_EXPRESSION "export_deck_small.md[^\n]*\nprepare_default.md[^\n]*\npull_small.md[^\n]*\nscaling.md[^\n]*\nscaling_2t.md[^\n]*\nscaling_lammps.md[^\n]*\nscaling_lammps_2t.md[^\n]*\nrun_all refused to overwrite")
endif()
