# The commit is read at configure time and again at every build, so `rodpull --version`
# names the tree it was built from even when nobody re-runs cmake.
set(RODPULL_VERSION_IN ${CMAKE_CURRENT_LIST_DIR}/version.cpp.in)
set(RODPULL_VERSION_OUT ${CMAKE_BINARY_DIR}/generated/version.cpp)
add_custom_target(rodpull_git_version
  COMMAND ${CMAKE_COMMAND} -DIN=${RODPULL_VERSION_IN} -DOUT=${RODPULL_VERSION_OUT}
          -DSRC=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DCOMPILER=${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}
          -P ${CMAKE_CURRENT_LIST_DIR}/WriteVersion.cmake
  BYPRODUCTS ${RODPULL_VERSION_OUT})
