# One library per layer; the link graph enforces the dependency direction of docs/ARCHITECTURE.md:
# core <- contact, neighbor, geometry <- engine <- (measure, scenario) <- (analysis, io) <- app
set(RODPULL_INCLUDE_ROOT ${PROJECT_SOURCE_DIR}/src)

add_library(rodpull_core
  core/particles.cpp
  ${RODPULL_VERSION_OUT})
add_dependencies(rodpull_core rodpull_git_version)
target_include_directories(rodpull_core PUBLIC ${RODPULL_INCLUDE_ROOT})
target_link_libraries(rodpull_core PUBLIC rodpull_options)

add_library(rodpull_geometry geometry/rod.cpp geometry/lattice_fill.cpp)
target_link_libraries(rodpull_geometry PUBLIC rodpull_core)

add_library(rodpull_neighbor neighbor/pair_list.cpp)
target_link_libraries(rodpull_neighbor PUBLIC rodpull_core)

add_library(rodpull_engine engine/simulation.cpp engine/settling_bed.cpp)
target_link_libraries(rodpull_engine PUBLIC rodpull_neighbor rodpull_geometry)

add_executable(rodpull
  app/main.cpp
  app/cmd_demo.cpp)
target_link_libraries(rodpull PRIVATE rodpull_engine CLI11::CLI11 fmt::fmt)
set_target_properties(rodpull PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_library(rodpull_io io/lammps_data.cpp io/lammps_deck.cpp)
target_link_libraries(rodpull_io PUBLIC rodpull_engine)
