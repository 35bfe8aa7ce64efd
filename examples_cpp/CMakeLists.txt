# deltamush_openmesh: the C API driven from C++ on meshes loaded with OpenMesh, and a ctest
# corpus proving that the library sees the same topology as OpenMesh. Build and run:
#   cmake -S examples_cpp -B build/examples_cpp -DCMAKE_BUILD_TYPE=Release
#   cmake --build build/examples_cpp -j2 && ctest --test-dir build/examples_cpp --output-on-failure
# Needs Debian's libopenmesh-dev (OpenMesh 9) and the Rust toolchain; python3 (standard
# library only) exports the shared characters from ../shared/data/assets when present.
cmake_minimum_required(VERSION 3.22)
project(deltamush_openmesh LANGUAGES CXX)
include(CTest)

include(${CMAKE_CURRENT_SOURCE_DIR}/../cmake/DeltamushCargo.cmake)
# OpenMeshConfig.cmake defines un-namespaced targets and no version file: no version here.
find_package(OpenMesh REQUIRED)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# GCC 12 reports a -Wmaybe-uninitialized false positive inside OpenMesh's property vectors.
set(DM_CXX_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wno-maybe-uninitialized)

# The OpenMesh side (loading, the expected topology), testable without the library.
add_library(dm_openmesh_reference STATIC src/mesh_loader.cpp src/expected_topology.cpp)
target_include_directories(dm_openmesh_reference PUBLIC src)
target_compile_options(dm_openmesh_reference PRIVATE ${DM_CXX_WARNINGS})
target_link_libraries(dm_openmesh_reference PUBLIC OpenMeshCore)

add_executable(deltamush_openmesh
  src/main.cpp src/mesh_arrays.cpp src/deltamush.cpp src/parity.cpp src/deform.cpp)
target_compile_options(deltamush_openmesh PRIVATE ${DM_CXX_WARNINGS})
target_link_libraries(deltamush_openmesh PRIVATE dm_openmesh_reference dm_static)

add_executable(test_expected_topology tests/test_expected_topology.cpp)
target_compile_options(test_expected_topology PRIVATE ${DM_CXX_WARNINGS})
target_link_libraries(test_expected_topology PRIVATE dm_openmesh_reference)
add_test(NAME expected_topology COMMAND test_expected_topology)

# Every corpus test runs twice, the second time under valgrind when it is installed: a reader
# that uses uninitialised memory makes a test pass or fail by chance (OpenMesh 9's OFF reader
# did, on a truncated file and on a comment line after the header).
find_program(DM_VALGRIND valgrind)
if(DM_VALGRIND)
  set(DM_MEMCHECK ${DM_VALGRIND} --error-exitcode=99 -q)
else()
  message(WARNING "valgrind missing: the corpus is not read under memcheck")
endif()

# --- parity over the hand-written corpus ------------------------------------------------------
file(GLOB DM_CORPUS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.obj ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.off
  ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.ply ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.stl)
foreach(mesh ${DM_CORPUS})
  get_filename_component(name ${mesh} NAME)
  add_test(NAME parity_${name} COMMAND deltamush_openmesh parity ${mesh})
  if(DM_VALGRIND)
    add_test(NAME memcheck_parity_${name}
      COMMAND ${DM_MEMCHECK} $<TARGET_FILE:deltamush_openmesh> parity ${mesh})
  endif()
endforeach()

# --- files that must be refused (exit code 2 and a message naming the problem) ----------------
function(dm_expect_failure name regex)
  set(script ${CMAKE_CURRENT_SOURCE_DIR}/tools/expect_failure.cmake)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deltamush_openmesh>;${ARGN}"
    -DEXIT_CODE=2 "-DREGEX=${regex}" -P ${script})
  if(DM_VALGRIND)
    add_test(NAME memcheck_${name} COMMAND ${CMAKE_COMMAND}
      "-DCMD=${DM_MEMCHECK};$<TARGET_FILE:deltamush_openmesh>;${ARGN}"
      -DEXIT_CODE=2 "-DREGEX=${regex}" -P ${script})
  endif()
endfunction()
set(DM_BAD ${CMAKE_CURRENT_SOURCE_DIR}/corpus/bad)
dm_expect_failure(refuse_missing_file "cannot open file" parity ${DM_BAD}/does_not_exist.obj)
dm_expect_failure(refuse_garbage "not a PLY file" parity ${DM_BAD}/garbage.ply)
dm_expect_failure(refuse_unknown_ply_header "malformed PLY header" parity ${DM_BAD}/unknown_header_line.ply)
dm_expect_failure(refuse_truncated "does not have" parity ${DM_BAD}/truncated.off)
dm_expect_failure(refuse_missing_face "does not have" parity ${DM_BAD}/missing_face.off)
dm_expect_failure(refuse_face_index_out_of_range "does not have" parity ${DM_BAD}/face_index_out_of_range.off)
dm_expect_failure(refuse_empty_off "empty mesh" parity ${DM_BAD}/empty.off)
dm_expect_failure(refuse_points_only "empty mesh" parity ${DM_BAD}/points_only.obj)
dm_expect_failure(refuse_unknown_extension "cannot read this file" parity ${DM_BAD}/mesh.xyz)
dm_expect_failure(refuse_bad_arguments "usage" parity)

# --- the shared characters, exported to OBJ/PLY at build time --------------------------------
set(DM_ASSETS "${DM_CRATE_DIR}/../shared/data/assets" CACHE PATH "Shared character assets")
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND EXISTS "${DM_ASSETS}/huesitos.glb")
  set(DM_CHARACTERS
    huesitos.obj Fox.obj CesiumMan.ply BCN_Epileptic.obj MakeHuman_female_game_engine.ply
    MakeHuman_female_game_engine_subdiv1.obj)
  set(DM_CHARACTER_FILES)
  foreach(out ${DM_CHARACTERS})
    get_filename_component(stem ${out} NAME_WE)
    set(path ${CMAKE_CURRENT_BINARY_DIR}/characters/${out})
    add_custom_command(OUTPUT ${path}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/characters
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/glb_to_mesh.py
              ${DM_ASSETS}/${stem}.glb ${path}
      DEPENDS ${DM_ASSETS}/${stem}.glb ${CMAKE_CURRENT_SOURCE_DIR}/tools/glb_to_mesh.py
      COMMENT "export ${stem}.glb -> ${out}")
    list(APPEND DM_CHARACTER_FILES ${path})
    add_test(NAME parity_character_${out} COMMAND deltamush_openmesh parity ${path})
  endforeach()
  add_custom_target(dm_characters ALL DEPENDS ${DM_CHARACTER_FILES})
  set(DM_CHARACTER_DIR ${CMAKE_CURRENT_BINARY_DIR}/characters)
else()
  message(WARNING "python3 or ${DM_ASSETS} missing: the shared characters are not tested")
endif()

# --- the worked example: deform (fails if the result adds an intersection while the mush had
# no contact), then check that the written mesh kept its topology ---------------------------
function(dm_deform_test name mesh out)
  set(path ${CMAKE_CURRENT_BINARY_DIR}/deformed/${out})
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/deformed)
  add_test(NAME deform_${name} COMMAND deltamush_openmesh deform ${mesh} ${path})
  set_tests_properties(deform_${name} PROPERTIES FIXTURES_SETUP deformed_${name})
  add_test(NAME parity_deformed_${name} COMMAND deltamush_openmesh parity ${path})
  set_tests_properties(parity_deformed_${name} PROPERTIES FIXTURES_REQUIRED deformed_${name})
endfunction()
dm_deform_test(tube ${CMAKE_CURRENT_SOURCE_DIR}/corpus/closed_tube_quads.obj tube.obj)
dm_deform_test(fin ${CMAKE_CURRENT_SOURCE_DIR}/corpus/nonmanifold_fin.obj fin.off)
if(DEFINED DM_CHARACTER_DIR)
  dm_deform_test(huesitos ${DM_CHARACTER_DIR}/huesitos.obj huesitos.ply)
  dm_deform_test(CesiumMan ${DM_CHARACTER_DIR}/CesiumMan.ply CesiumMan.obj)
endif()
