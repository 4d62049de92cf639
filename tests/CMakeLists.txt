# fdem tests: Catch2 v2 (Debian 12's catch2 2.13), one CTest test per Catch2 test case.
find_package(Catch2 REQUIRED)
include(Catch)

# Catch2's main(), compiled once and shared by every test executable.
add_library(fdem_catch_main STATIC catch_main.cpp)
target_link_libraries(fdem_catch_main PUBLIC Catch2::Catch2)
target_compile_features(fdem_catch_main PUBLIC cxx_std_17)
fdem_target_native(fdem_catch_main)

# fdem_add_test(<name> [QUICK] [COST <c>] <source>...): a test executable linking fdem::fdem and
# the Catch2 main, with fdem's warning flags; each TEST_CASE becomes a CTest test named
# "<name>.<test case>".
#   QUICK: the whole executable runs in about a second; it gets FDEM_QUICK_TEST_FLAGS after the
#     build type's flags (the sanitized presets: -O0, a third less compile time under ASan+UBSan
#     for a second or two more of running).
#   COST <c>: its test cases' CTest COST (ctest -j starts the costliest first), for the ones that
#     run long enough to leave a tail when started late; <c> is about their seconds under the ci
#     preset.
#
# Tags: test cases tagged [hard] form the stability suite, [slow] marks the longer ones. Nothing
# in CMake depends on them; select them by running an executable directly, e.g.
#   build/release/tests/test_xxx "[hard]"      or      build/release/tests/test_xxx "~[slow]"
function(fdem_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "QUICK" "COST" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE fdem::fdem fdem_catch_main)
  fdem_target_warnings(${name})
  fdem_target_native(${name})
  if(arg_QUICK)
    separate_arguments(_fdem_quick_flags UNIX_COMMAND "${FDEM_QUICK_TEST_FLAGS}")
    target_compile_options(${name} PRIVATE ${_fdem_quick_flags})
  endif()
  set(_fdem_test_properties "")
  if(arg_COST)
    set(_fdem_test_properties PROPERTIES COST ${arg_COST})
  endif()
  # Catch2 v2's catch_discover_tests() has no DISCOVERY_TIMEOUT option (that came with Catch2 v3)
  # and lists the test cases at build time without any timeout, so none is passed here.
  catch_discover_tests(${name} TEST_PREFIX "${name}." ${_fdem_test_properties})
endfunction()

# ---- test executables: add one line per test file ----------------------------------------------
fdem_add_test(test_version QUICK test_version.cpp)
fdem_add_test(test_build_config QUICK test_build_config.cpp)
fdem_add_test(test_lem QUICK test_lem.cpp)
fdem_add_test(test_lem_effects QUICK test_lem_effects.cpp)
fdem_add_test(test_geometry QUICK test_geometry.cpp)
fdem_add_test(test_contacts QUICK test_contacts.cpp)
fdem_add_test(test_incline QUICK test_incline.cpp)
fdem_add_test(test_sweep QUICK test_sweep.cpp)
fdem_add_test(test_run_across QUICK test_run_across.cpp)
fdem_add_test(test_toppling QUICK test_toppling.cpp)
fdem_add_test(test_elastic QUICK test_elastic.cpp)
fdem_add_test(test_oscillation test_oscillation.cpp)
fdem_add_test(test_damping QUICK test_damping.cpp)
fdem_add_test(test_hard_cases QUICK test_hard_cases.cpp)
fdem_add_test(test_hard_cases_time QUICK test_hard_cases_time.cpp)
fdem_add_test(test_scene test_scene.cpp)
fdem_add_test(test_hard_cases_slope QUICK test_hard_cases_slope.cpp)
fdem_add_test(test_bad_input test_bad_input.cpp)
fdem_add_test(test_strength test_strength.cpp)
fdem_add_test(test_plane_strain_vs_3d test_plane_strain_vs_3d.cpp)
fdem_add_test(test_determinism test_determinism.cpp)
# test_slope's "march refinement ..." took 166 s under the ci preset (2026-12-19, ae8e533).
fdem_add_test(test_slope COST 166 test_slope.cpp)
fdem_add_test(test_factor_of_safety test_factor_of_safety.cpp)
fdem_add_test(test_effects test_effects.cpp)
fdem_add_test(test_fuzz_geometry test_fuzz_geometry.cpp)
fdem_add_test(test_checkpoint test_checkpoint.cpp)
# The program test_checkpoint kills mid-run and resumes (fork/exec).
add_executable(checkpoint_child checkpoint_child.cpp)
target_link_libraries(checkpoint_child PRIVATE fdem::fdem)
fdem_target_warnings(checkpoint_child)
add_dependencies(test_checkpoint checkpoint_child)
target_compile_definitions(test_checkpoint
                           PRIVATE FDEM_CHECKPOINT_CHILD="$<TARGET_FILE:checkpoint_child>")
fdem_add_test(test_vtk test_vtk.cpp)
fdem_add_test(test_tilt test_tilt.cpp)
fdem_add_test(test_initial_state test_initial_state.cpp)
if(tomlplusplus_FOUND)
  fdem_add_test(test_scene_file test_scene_file.cpp)
  target_link_libraries(test_scene_file PRIVATE tomlplusplus::tomlplusplus)
  target_compile_definitions(test_scene_file PRIVATE FDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  fdem_add_test(test_tilt_file test_tilt_file.cpp)
  target_link_libraries(test_tilt_file PRIVATE tomlplusplus::tomlplusplus)
  target_compile_definitions(test_tilt_file PRIVATE FDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  fdem_add_test(test_fuzz_regressions test_fuzz_regressions.cpp)
  target_link_libraries(test_fuzz_regressions PRIVATE tomlplusplus::tomlplusplus)
  target_compile_definitions(test_fuzz_regressions PRIVATE FDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
fdem_add_test(test_sweep_shard test_sweep_shard.cpp)
fdem_add_test(test_stochastic test_stochastic.cpp)
if(FDEM_HAS_MPI)
  # The MPI tests run sweep_probe serially and under mpirun (as root in CI, oversubscribed on a
  # small machine, unbound so that a rank's threads may use every core).
  add_executable(sweep_probe mpi/sweep_probe.cpp)
  target_link_libraries(sweep_probe PRIVATE fdem::mpi)
  fdem_target_warnings(sweep_probe)
  fdem_add_test(test_sweep_mpi test_sweep_mpi.cpp)
  target_compile_definitions(test_sweep_mpi PRIVATE
    FDEM_TEST_MPIEXEC="${FDEM_MPIEXEC}"
    FDEM_TEST_PROBE="$<TARGET_FILE:sweep_probe>")
  add_dependencies(test_sweep_mpi sweep_probe)
endif()
# ---- end of test executables -------------------------------------------------------------------

# ---- VTK files read by VTK ---------------------------------------------------------------------
# write_vtk_cases writes the files of small scenes and a manifest of what they must hold (from the
# model's API); check_vtk.py loads every one with VTK's own XML readers and compares. VTK comes
# from Python (Debian python3-vtk9, installed by scripts/install_deps.sh): without it configure
# fails, since a test that VTK cannot run would prove nothing.
set(FDEM_PYTHON_VTK "" CACHE FILEPATH
    "Python 3 with VTK's bindings (python3-vtk9) for the VTK reader test; empty = search")
set(_fdem_vtk_probe "from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader")
if(FDEM_PYTHON_VTK)
  set(_fdem_python_candidates ${FDEM_PYTHON_VTK})
else()
  find_package(Python3 COMPONENTS Interpreter QUIET)
  # pyenv and virtual environments shadow the system python3 that python3-vtk9 installs into.
  set(_fdem_python_candidates ${Python3_EXECUTABLE} /usr/bin/python3)
endif()
set(_fdem_python_vtk "")
foreach(_py IN LISTS _fdem_python_candidates)
  execute_process(COMMAND ${_py} -c "${_fdem_vtk_probe}" RESULT_VARIABLE _rc OUTPUT_QUIET
                  ERROR_QUIET)
  if(_rc EQUAL 0)
    set(_fdem_python_vtk ${_py})
    break()
  endif()
endforeach()
if(NOT _fdem_python_vtk)
  message(FATAL_ERROR "fdem: the VTK reader test needs Python 3 with VTK (Debian: python3-vtk9; "
          "bash scripts/install_deps.sh installs it). Tried: ${_fdem_python_candidates}. Set "
          "FDEM_PYTHON_VTK to an interpreter that can run: ${_fdem_vtk_probe}")
endif()
message(STATUS "fdem: VTK reader test uses ${_fdem_python_vtk}")
add_executable(write_vtk_cases vtk/write_vtk_cases.cpp)
target_link_libraries(write_vtk_cases PRIVATE fdem::fdem)
fdem_target_warnings(write_vtk_cases)
fdem_target_native(write_vtk_cases)
add_test(NAME vtk_write_cases
  COMMAND write_vtk_cases ${CMAKE_CURRENT_BINARY_DIR}/vtk_cases)
add_test(NAME vtk_read_with_vtk
  COMMAND ${_fdem_python_vtk} ${CMAKE_CURRENT_SOURCE_DIR}/vtk/check_vtk.py
          ${CMAKE_CURRENT_BINARY_DIR}/vtk_cases)
set_tests_properties(vtk_write_cases PROPERTIES FIXTURES_SETUP fdem_vtk_cases TIMEOUT 300)
set_tests_properties(vtk_read_with_vtk PROPERTIES FIXTURES_REQUIRED fdem_vtk_cases TIMEOUT 300)

# ---- the headers' layers and the umbrella header ----------------------------------------------
# check_headers.py reads the layer order from docs/ARCHITECTURE.md ("## Layers": a header includes
# only its own folder and the layers below it) and the opt-in headers from fdem/fdem.hpp's
# leading comment (every other header must be in the umbrella).
foreach(_check layers umbrella)
  add_test(NAME headers.${_check}
    COMMAND ${_fdem_python_vtk} ${CMAKE_CURRENT_SOURCE_DIR}/headers/check_headers.py
            ${PROJECT_SOURCE_DIR} ${_check})
endforeach()

# ---- downstream consumers ----------------------------------------------------------------------
# Both configure, build and run tests/downstream against this fdem: once through an install of
# this build tree into a fresh prefix (find_package), once through add_subdirectory.
set(_fdem_downstream_args
  -DFDEM_SOURCE=${PROJECT_SOURCE_DIR}
  -DFDEM_BINARY=${PROJECT_BINARY_DIR}
  -DFDEM_EXPECTED_VERSION=${PROJECT_VERSION}
  -DFDEM_USE_OPENMP=${FDEM_USE_OPENMP}
  -DDOWNSTREAM_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/downstream
  -DBUILD_CONFIG=$<CONFIG>
  -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
  -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
  -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}")

add_test(NAME downstream_install
  COMMAND ${CMAKE_COMMAND} ${_fdem_downstream_args}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream_install
          -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run_install_test.cmake)
add_test(NAME downstream_subdirectory
  COMMAND ${CMAKE_COMMAND} ${_fdem_downstream_args}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream_subdirectory
          -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run_subdirectory_test.cmake)
set_tests_properties(downstream_install downstream_subdirectory PROPERTIES TIMEOUT 600)
