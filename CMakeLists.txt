cmake_minimum_required(VERSION 3.20)

# The version lives in include/fdem/version.hpp only; read it from there.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/fdem/version.hpp" _fdem_version_lines
     REGEX "^#define FDEM_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define FDEM_VERSION_${_part} +([0-9]+)" _match "${_fdem_version_lines}")
  if(NOT _match)
    message(FATAL_ERROR "fdem: could not parse FDEM_VERSION_${_part} from include/fdem/version.hpp")
  endif()
  set(_fdem_version_${_part} "${CMAKE_MATCH_1}")
endforeach()

project(fdem
  VERSION ${_fdem_version_MAJOR}.${_fdem_version_MINOR}.${_fdem_version_PATCH}
  DESCRIPTION "Header-only face-to-face DEM for jointed rock"
  LANGUAGES CXX)

# PROJECT_IS_TOP_LEVEL needs CMake 3.21; compare source dirs to stay on 3.20.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(FDEM_IS_TOP_LEVEL ON)
else()
  set(FDEM_IS_TOP_LEVEL OFF)
endif()

option(FDEM_USE_OPENMP "Link OpenMP when it is found (otherwise fdem runs serially)" ON)
option(FDEM_BUILD_TESTS "Build the fdem tests" ${FDEM_IS_TOP_LEVEL})
option(FDEM_BUILD_BENCHMARKS "Build the fdem benchmarks" ${FDEM_IS_TOP_LEVEL})
option(FDEM_BUILD_EXAMPLES "Build the fdem examples" ${FDEM_IS_TOP_LEVEL})
option(FDEM_USE_MPI "Build the MPI sweep runner (fdem::mpi, fdem/sweep/mpi_runner.hpp) and its tests"
       OFF)
option(FDEM_WARNINGS_AS_ERRORS "Add -Werror to fdem's own tests, benchmarks and examples" OFF)
option(FDEM_NATIVE "Add -march=native to fdem's tests, benchmarks and examples (never exported)"
       OFF)
set(FDEM_QUICK_TEST_FLAGS "" CACHE STRING
    "Compile options added after the build type's for the tests that run in about a second (tests/CMakeLists.txt: QUICK; the ci preset: -O0)")
set(FDEM_EXAMPLE_FLAGS "" CACHE STRING
    "Compile options added after the build type's for the examples and the runner (the ci preset: -O0)")

# Default to an optimised build (CMake's Release flags for GCC/Clang are -O3 -DNDEBUG).
if(FDEM_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
  message(STATUS "fdem: CMAKE_BUILD_TYPE not set, using Release")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(fdemWarnings)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

set(FDEM_HAS_OPENMP OFF)
if(FDEM_USE_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    set(FDEM_HAS_OPENMP ON)
  endif()
endif()
if(FDEM_HAS_OPENMP)
  message(STATUS "fdem: OpenMP ${OpenMP_CXX_VERSION} found - building parallel")
else()
  message(STATUS "fdem: OpenMP not found/disabled - building serial")
endif()

add_library(fdem INTERFACE)
add_library(fdem::fdem ALIAS fdem)
# C++17 is what the headers need (if constexpr, fold expressions); Debian 12's g++ 12, Catch2 v2
# and Google Benchmark 1.7 all support it fully.
target_compile_features(fdem INTERFACE cxx_std_17)
target_include_directories(fdem INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Eigen3::Eigen is an imported target, so CMake passes its include dir with -isystem and Eigen's
# own warnings cannot break -Werror builds.
target_link_libraries(fdem INTERFACE Eigen3::Eigen)
# std::thread (fdem/parallel/run_across.hpp: independent jobs on threads of their own).
find_package(Threads REQUIRED)
target_link_libraries(fdem INTERFACE Threads::Threads)
if(FDEM_HAS_OPENMP)
  target_link_libraries(fdem INTERFACE OpenMP::OpenMP_CXX)
  target_compile_definitions(fdem INTERFACE FDEM_HAS_OPENMP=1)
endif()

# MPI is optional and never on fdem::fdem: fdem::mpi adds it for code that includes
# fdem/sweep/mpi_runner.hpp (the sweep examples use it when it exists).
set(FDEM_HAS_MPI OFF)
if(FDEM_USE_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "fdem: FDEM_USE_MPI=ON but no MPI was found (Debian: apt-get install "
                        "libopenmpi-dev openmpi-bin, or bash scripts/install_deps.sh); configure "
                        "with -DFDEM_USE_MPI=OFF to build without it")
  endif()
  find_program(FDEM_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
  if(NOT FDEM_MPIEXEC)
    message(FATAL_ERROR "fdem: FDEM_USE_MPI=ON but mpirun was not found (Debian: openmpi-bin)")
  endif()
  set(FDEM_HAS_MPI ON)
  add_library(fdem_mpi INTERFACE)
  add_library(fdem::mpi ALIAS fdem_mpi)
  target_link_libraries(fdem_mpi INTERFACE fdem MPI::MPI_CXX)
  target_compile_definitions(fdem_mpi INTERFACE FDEM_HAS_MPI=1)
  message(STATUS "fdem: MPI ${MPI_CXX_VERSION} found - sweeps run over ranks (${FDEM_MPIEXEC})")
endif()

# ---- install and export -------------------------------------------------------------------------
set(FDEM_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/fdem"
    CACHE STRING "Where fdemConfig.cmake is installed, relative to the prefix")

install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/include/fdem"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(TARGETS fdem EXPORT fdemTargets)
install(EXPORT fdemTargets
        FILE fdemTargets.cmake
        NAMESPACE fdem::
        DESTINATION "${FDEM_INSTALL_CMAKEDIR}")

configure_package_config_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/cmake/fdemConfig.cmake.in"
  "${CMAKE_CURRENT_BINARY_DIR}/fdemConfig.cmake"
  INSTALL_DESTINATION "${FDEM_INSTALL_CMAKEDIR}")
write_basic_package_version_file(
  "${CMAKE_CURRENT_BINARY_DIR}/fdemConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion
  ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/fdemConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/fdemConfigVersion.cmake"
        DESTINATION "${FDEM_INSTALL_CMAKEDIR}")

# ---- tests, benchmarks, examples ---------------------------------------------------------------
# Scene files (fdem/io/scene_file.hpp) need toml++ and the runner and examples parse their
# options with CLI11 (Debian libtomlplusplus-dev, libcli11-dev; scripts/install_deps.sh). Only
# the programs and tests that use them look for them: fdem::fdem needs neither.
if(FDEM_BUILD_TESTS OR FDEM_BUILD_EXAMPLES)
  # REQUIRED: the scene-file tests and the runner must never be skipped silently.
  find_package(tomlplusplus 3 REQUIRED)
endif()
if(FDEM_BUILD_EXAMPLES)
  find_package(CLI11 2 REQUIRED)
endif()
if(FDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FDEM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FDEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
