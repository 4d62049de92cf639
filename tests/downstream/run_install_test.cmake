# downstream_install test (cmake -P): installs the current fdem build tree into a fresh prefix
# under WORK_DIR, checks that the installed headers are those of the source tree right now, then
# configures tests/downstream with CMAKE_PREFIX_PATH=<prefix> (find_package(fdem)), builds and
# runs it. Extra -D: FDEM_SOURCE, FDEM_BINARY (see downstream_common.cmake for the rest).
include("${CMAKE_CURRENT_LIST_DIR}/downstream_common.cmake")

foreach(_var FDEM_SOURCE FDEM_BINARY)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "downstream_install: -D${_var}=... is required")
  endif()
endforeach()

set(_prefix "${WORK_DIR}/prefix")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

set(_install_args)
if(BUILD_CONFIG)
  set(_install_args --config "${BUILD_CONFIG}")
endif()
message(STATUS "downstream_install: installing ${FDEM_BINARY} into ${_prefix}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${FDEM_BINARY}" --prefix "${_prefix}"
                        ${_install_args}
                COMMAND_ERROR_IS_FATAL ANY)

# The installed header tree must be exactly include/fdem as it is now.
file(GLOB_RECURSE _src_headers RELATIVE "${FDEM_SOURCE}/include" "${FDEM_SOURCE}/include/fdem/*")
file(GLOB_RECURSE _dst_headers RELATIVE "${_prefix}/include" "${_prefix}/include/fdem/*")
list(SORT _src_headers)
list(SORT _dst_headers)
if(NOT _src_headers STREQUAL _dst_headers)
  message(FATAL_ERROR "downstream_install: installed headers differ from the source tree\n"
                      "source:    ${_src_headers}\ninstalled: ${_dst_headers}")
endif()
foreach(_h IN LISTS _src_headers)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${FDEM_SOURCE}/include/${_h}"
                          "${_prefix}/include/${_h}"
                  RESULT_VARIABLE _diff)
  if(NOT _diff EQUAL 0)
    message(FATAL_ERROR "downstream_install: installed ${_h} differs from the source tree")
  endif()
endforeach()
list(LENGTH _src_headers _n)
message(STATUS "downstream_install: ${_n} headers installed and identical to the source tree")

fdem_downstream_build_and_run(
  "-DCMAKE_PREFIX_PATH=${_prefix}"
  "-DFDEM_EXPECTED_PREFIX=${_prefix}"
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
