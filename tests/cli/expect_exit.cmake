# Runs one program and checks how it ended: ctest -P script, called by fdem_cli_test().
#   -DCOMMAND="prog;arg;..."  -DEXPECT_RC=N  -DEXPECT_STDERR=regex  [-DEXPECT_STDOUT=regex]
#   [-DNOT_CREATED=path]  [-DCREATED=path;path...]
# Fails unless the exit code is EXPECT_RC and stderr (stdout) matches EXPECT_STDERR
# (EXPECT_STDOUT); with NOT_CREATED, also when that path exists afterwards (a refused input
# writes nothing); with CREATED, unless each of those files exists.
if(NOT_CREATED AND EXISTS "${NOT_CREATED}")
  file(REMOVE_RECURSE "${NOT_CREATED}")
endif()
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 120)
if(NOT rc STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_RC}\nstdout: ${out}\nstderr: ${err}")
endif()
if(NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "stderr does not match '${EXPECT_STDERR}':\n${err}")
endif()
if(DEFINED EXPECT_STDOUT AND NOT out MATCHES "${EXPECT_STDOUT}")
  message(FATAL_ERROR "stdout does not match '${EXPECT_STDOUT}':\n${out}")
endif()
foreach(f IN LISTS CREATED)
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "${f} was not written")
  endif()
endforeach()
if(NOT_CREATED AND EXISTS "${NOT_CREATED}")
  message(FATAL_ERROR "${NOT_CREATED} was written although the input was refused")
endif()
message(STATUS "exit ${rc}: ${err}")
