# downstream_subdirectory test (cmake -P): configures tests/downstream with
# add_subdirectory(<fdem source dir>), builds and runs it. Extra -D: FDEM_SOURCE, FDEM_USE_OPENMP
# (see downstream_common.cmake for the rest).
include("${CMAKE_CURRENT_LIST_DIR}/downstream_common.cmake")

if(NOT DEFINED FDEM_SOURCE OR FDEM_SOURCE STREQUAL "")
  message(FATAL_ERROR "downstream_subdirectory: -DFDEM_SOURCE=... is required")
endif()
if(NOT DEFINED FDEM_USE_OPENMP)
  set(FDEM_USE_OPENMP ON)
endif()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

fdem_downstream_build_and_run("-DFDEM_SOURCE_DIR=${FDEM_SOURCE}"
                              "-DFDEM_USE_OPENMP=${FDEM_USE_OPENMP}")
