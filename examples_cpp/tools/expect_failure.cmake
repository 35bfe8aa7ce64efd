# ctest helper: runs CMD (a ;-list) and passes only if it exits with EXIT_CODE and its
# stderr matches REGEX. Usage: cmake -DCMD=... -DEXIT_CODE=2 -DREGEX=... -P expect_failure.cmake
execute_process(COMMAND ${CMD} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("exit code ${code}\nstdout: ${out}\nstderr: ${err}")
if(NOT code STREQUAL "${EXIT_CODE}")
  message(FATAL_ERROR "expected exit code ${EXIT_CODE}, got ${code}")
endif()
if(NOT err MATCHES "${REGEX}")
  message(FATAL_ERROR "stderr does not match '${REGEX}'")
endif()
