# Builds the deltamush Rust library with cargo and exposes it to CMake as two imported
# targets, `dm_static` (libdeltamush.a) and `dm_shared` (libdeltamush.so), both carrying the
# include directory of deltamush.h. Used by capi_tests/ and examples_cpp/.
#
# Cache variables:
#   DM_CRATE_DIR         crate root (default: the directory above this file)
#   DM_CARGO_TARGET_DIR  cargo's target directory (default: <build>/cargo; point several
#                        builds of ONE checkout at one directory to compile the library once;
#                        sharing it between two checkouts can leave a stale library behind)
#   DM_CARGO_PROFILE     cargo profile of the library (default: release)
include_guard(GLOBAL)

get_filename_component(_dm_default_crate "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
set(DM_CRATE_DIR "${_dm_default_crate}" CACHE PATH "deltamush crate root")
set(DM_CARGO_TARGET_DIR "${CMAKE_BINARY_DIR}/cargo" CACHE PATH "cargo target directory")
set(DM_CARGO_PROFILE "release" CACHE STRING "cargo profile used to build the library")

find_program(CARGO cargo REQUIRED HINTS "$ENV{HOME}/.cargo/bin")
find_package(Threads REQUIRED)

if(DM_CARGO_PROFILE STREQUAL "dev")
  set(_dm_profile_dir debug)
else()
  set(_dm_profile_dir ${DM_CARGO_PROFILE})
endif()
set(DM_STATIC "${DM_CARGO_TARGET_DIR}/${_dm_profile_dir}/libdeltamush.a")
set(DM_SHARED "${DM_CARGO_TARGET_DIR}/${_dm_profile_dir}/libdeltamush.so")

# A target that always runs: cargo itself decides whether anything is stale. Only the
# library is built (no command-line tool dependencies).
add_custom_target(dm_cargo_build ALL
  COMMAND ${CMAKE_COMMAND} -E env CARGO_TARGET_DIR=${DM_CARGO_TARGET_DIR}
          ${CARGO} build --locked --lib --no-default-features --profile ${DM_CARGO_PROFILE}
          --manifest-path ${DM_CRATE_DIR}/Cargo.toml
  BYPRODUCTS ${DM_STATIC} ${DM_SHARED}
  WORKING_DIRECTORY ${DM_CRATE_DIR}
  USES_TERMINAL)

add_library(dm_static STATIC IMPORTED GLOBAL)
set_target_properties(dm_static PROPERTIES
  IMPORTED_LOCATION ${DM_STATIC}
  INTERFACE_INCLUDE_DIRECTORIES ${DM_CRATE_DIR}/include)
# What `--print native-static-libs` lists for the staticlib on Linux.
target_link_libraries(dm_static INTERFACE Threads::Threads ${CMAKE_DL_LIBS} m)
add_dependencies(dm_static dm_cargo_build)

add_library(dm_shared SHARED IMPORTED GLOBAL)
set_target_properties(dm_shared PROPERTIES
  IMPORTED_LOCATION ${DM_SHARED}
  IMPORTED_NO_SONAME TRUE
  INTERFACE_INCLUDE_DIRECTORIES ${DM_CRATE_DIR}/include)
add_dependencies(dm_shared dm_cargo_build)
