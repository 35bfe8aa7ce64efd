# C tests of the deltamush C API. Build and run:
#   cmake -S capi_tests -B build/capi_tests -DCMAKE_BUILD_TYPE=Release
#   cmake --build build/capi_tests -j2 && ctest --test-dir build/capi_tests --output-on-failure
# With -DDM_SANITIZE=ON the C side is built with AddressSanitizer and UBSan.
cmake_minimum_required(VERSION 3.22)
project(dm_capi_tests LANGUAGES C CXX)
include(CTest)

option(DM_SANITIZE "Build the C tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DM_REQUIRE_CBINDGEN "Fail configuration when cbindgen (for the header drift test) is missing" ON)

include(${CMAKE_CURRENT_SOURCE_DIR}/../cmake/DeltamushCargo.cmake)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

set(DM_WARNINGS -Wall -Wextra -Wpedantic -Werror)
set(DM_SANITIZERS)
if(DM_SANITIZE)
  set(DM_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
endif()

function(dm_test name source library)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${DM_WARNINGS} ${DM_SANITIZERS})
  target_link_options(${name} PRIVATE ${DM_SANITIZERS})
  target_link_libraries(${name} PRIVATE ${library} m)
  add_test(NAME ${name} COMMAND ${name})
  if(library STREQUAL "dm_shared")
    get_filename_component(_dir ${DM_SHARED} DIRECTORY)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${_dir}")
  endif()
endfunction()

dm_test(capi_static test_capi.c dm_static)
dm_test(capi_shared test_capi.c dm_shared)
dm_test(ccd_static test_ccd.c dm_static)
dm_test(header_cxx test_header_cxx.cpp dm_static)

find_program(CBINDGEN cbindgen HINTS "$ENV{HOME}/.cargo/bin")
if(CBINDGEN)
  # Regenerates the header into the build tree and compares it with the checked-in one
  # (without touching the checked-in file).
  add_test(NAME header_up_to_date
    COMMAND ${CMAKE_COMMAND} -DCBINDGEN=${CBINDGEN} -DCRATE=${DM_CRATE_DIR}
            -DGENERATED=${CMAKE_CURRENT_BINARY_DIR}/deltamush.generated.h
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_header.cmake)
elseif(DM_REQUIRE_CBINDGEN)
  message(FATAL_ERROR "cbindgen 0.29.4 not found (cargo install cbindgen --version 0.29.4 --locked); "
                      "it runs the header drift test. -DDM_REQUIRE_CBINDGEN=OFF skips that test.")
endif()

# The C usage example of the README, extracted from it and compiled with the same flags,
# so the README cannot drift from the API.
file(READ ${DM_CRATE_DIR}/README.md DM_README)
string(REGEX MATCH "```c\n([^`]*)```" _dm_example "${DM_README}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "README.md has no ```c example block")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_example.c "${CMAKE_MATCH_1}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DM_CRATE_DIR}/README.md)
dm_test(readme_example ${CMAKE_CURRENT_BINARY_DIR}/readme_example.c dm_static)
