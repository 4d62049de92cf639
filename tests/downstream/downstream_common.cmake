# Shared by run_install_test.cmake and run_subdirectory_test.cmake (cmake -P scripts).
# Expects -D: DOWNSTREAM_SOURCE, WORK_DIR, FDEM_EXPECTED_VERSION, CMAKE_GENERATOR, CMAKE_CXX_COMPILER,
# and optionally CMAKE_MAKE_PROGRAM, CMAKE_CXX_FLAGS, CMAKE_EXE_LINKER_FLAGS, BUILD_CONFIG.

foreach(_var DOWNSTREAM_SOURCE WORK_DIR FDEM_EXPECTED_VERSION CMAKE_GENERATOR CMAKE_CXX_COMPILER)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "downstream test: -D${_var}=... is required")
  endif()
endforeach()

# fdem_downstream_build_and_run(<extra configure args>...): configure tests/downstream in
# ${WORK_DIR}/build with the same toolchain as the fdem build, build it, run it, check its output.
function(fdem_downstream_build_and_run)
  set(_build "${WORK_DIR}/build")
  set(_config_args
    -G "${CMAKE_GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    "-DFDEM_EXPECTED_VERSION=${FDEM_EXPECTED_VERSION}")
  if(CMAKE_MAKE_PROGRAM)
    list(APPEND _config_args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
  endif()
  if(BUILD_CONFIG)
    list(APPEND _config_args "-DCMAKE_BUILD_TYPE=${BUILD_CONFIG}")
  endif()

  message(STATUS "downstream: configuring ${_build}")
  execute_process(
    COMMAND "${CMAKE_COMMAND}" -S "${DOWNSTREAM_SOURCE}" -B "${_build}" ${_config_args} ${ARGN}
    COMMAND_ERROR_IS_FATAL ANY)

  set(_build_args)
  if(BUILD_CONFIG)
    set(_build_args --config "${BUILD_CONFIG}")
  endif()
  message(STATUS "downstream: building")
  execute_process(COMMAND "${CMAKE_COMMAND}" --build "${_build}" ${_build_args}
                  COMMAND_ERROR_IS_FATAL ANY)

  set(_exe "${_build}/downstream")
  if(NOT EXISTS "${_exe}" AND BUILD_CONFIG) # multi-config generators
    set(_exe "${_build}/${BUILD_CONFIG}/downstream")
  endif()
  message(STATUS "downstream: running ${_exe}")
  execute_process(COMMAND "${_exe}" OUTPUT_VARIABLE _out COMMAND_ERROR_IS_FATAL ANY)
  message(STATUS "downstream: ${_out}")
  if(NOT _out MATCHES "fdem ${FDEM_EXPECTED_VERSION}")
    message(FATAL_ERROR "downstream: expected 'fdem ${FDEM_EXPECTED_VERSION}' in the output")
  endif()
endfunction()
