cmake_minimum_required(VERSION 3.25)
project(rodpull VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RODPULL_NATIVE "Tune for the build machine (-march=native)" OFF)
option(RODPULL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RODPULL_TESTS "Build the test suite" ON)
option(RODPULL_BENCH "Build the micro-benchmarks" ON)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)  # HL: dimension scales of fields.h5
find_package(GSL REQUIRED)

add_library(rodpull_options INTERFACE)
target_compile_options(rodpull_options INTERFACE -Wall -Wextra -Wshadow)
# The release preset (the README's commands, CI) builds with -Werror: GCC 12 on Debian 12 builds
# the tree without a warning. Another compiler may warn where GCC 12 does not: configure with
# -DRODPULL_WERROR=OFF there.
option(RODPULL_WERROR "Treat compiler warnings as errors" OFF)
if(RODPULL_WERROR)
  target_compile_options(rodpull_options INTERFACE -Werror)
endif()
if(RODPULL_NATIVE)
  # Without fused multiply-adds, as the portable build has none (x86-64 baseline): the scalar law
  # then rounds as the vectorised pair and wall passes (compiled without contraction in every
  # build), and a run gives the same bits whichever preset built it.
  target_compile_options(rodpull_options INTERFACE -march=native -ffp-contract=off)
endif()
if(RODPULL_SANITIZE)
  target_compile_options(rodpull_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(rodpull_options INTERFACE -fsanitize=address,undefined)
endif()
target_link_libraries(rodpull_options INTERFACE OpenMP::OpenMP_CXX)

include(cmake/GitVersion.cmake)

add_subdirectory(src/rodpull)

# The Python side (the package rodpull and the report scripts) lives in share/rodpull/python
# beside the program, in the build tree (a link to python/) as in an install, and the program
# finds it relative to itself: an installed tree can be moved anywhere (docs/cluster.md).
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/rodpull)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/python ${CMAKE_BINARY_DIR}/share/rodpull/python SYMBOLIC)
include(GNUInstallDirs)
install(TARGETS rodpull RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY python/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rodpull/python
        FILES_MATCHING PATTERN "*.py" PATTERN "tests" EXCLUDE PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rodpull/examples)
install(DIRECTORY validation/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rodpull/validation
        PATTERN "results" EXCLUDE PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(RODPULL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RODPULL_BENCH)
  add_subdirectory(bench)
endif()
