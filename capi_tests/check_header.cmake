# Fails when include/deltamush.h differs from what cbindgen generates from src/capi/.
# Usage: cmake -DCBINDGEN=... -DCRATE=... -DGENERATED=... -P check_header.cmake
execute_process(
  COMMAND ${CBINDGEN} --version
  OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT version STREQUAL "cbindgen 0.29.4")
  message(FATAL_ERROR "the header is generated with cbindgen 0.29.4, found '${version}'")
endif()
execute_process(
  COMMAND ${CBINDGEN} --quiet --config ${CRATE}/cbindgen.toml --output ${GENERATED} ${CRATE}
  RESULT_VARIABLE generate_failed)
if(generate_failed)
  message(FATAL_ERROR "cbindgen failed on ${CRATE}")
endif()
execute_process(
  COMMAND ${CMAKE_COMMAND} -E compare_files ${GENERATED} ${CRATE}/include/deltamush.h
  RESULT_VARIABLE differs)
if(differs)
  message(FATAL_ERROR "include/deltamush.h is out of date with src/capi/. Regenerate it:\n"
                      "  cbindgen --config cbindgen.toml --output include/deltamush.h .")
endif()
message(STATUS "include/deltamush.h is up to date")
