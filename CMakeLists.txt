cmake_minimum_required(VERSION 3.20)
project(densa VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "DEM compaction of metal powders to full density, and calibration of the contact law")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DENSA_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DENSA_BUILD_BENCH "Build the benchmark programs (bench/)" ON)
option(DENSA_WERROR "Treat warnings as errors" OFF)

add_library(densa_warnings INTERFACE)
target_compile_options(densa_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${DENSA_WERROR}>:-Werror>)

# Version string recorded in every output file: project version plus the git commit, refreshed
# at every build (cmake/write_version.cmake).
set(DENSA_DATA_DIR "${CMAKE_SOURCE_DIR}/datasets")  # shipped data (env DENSA_DATA_DIR overrides)
set(DENSA_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/densa/version.hpp)
add_custom_target(densa_version ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${DENSA_VERSION_HEADER}
          -DPROJECT_VERSION=${PROJECT_VERSION} -DDENSA_DATA_DIR=${DENSA_DATA_DIR}
          -P ${CMAKE_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${DENSA_VERSION_HEADER}
  COMMENT "Densa version header")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(GSL 2.7 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)

# The Python module (apps/python, `import densa`): on by default when Python 3 (interpreter and
# headers) and pybind11 are found. The Debian interpreter is preferred: a pyenv or venv
# `python3` first on PATH may lack numpy (-DPython3_EXECUTABLE=... chooses another).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the densa module")
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(DENSA_PYTHON_FOUND OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(DENSA_PYTHON_FOUND ON)
endif()
set(DENSA_PYBIND11_FOUND NO)
if(pybind11_FOUND)
  set(DENSA_PYBIND11_FOUND "${pybind11_VERSION}")
endif()
if(NOT DENSA_PYTHON_FOUND AND (DENSA_BUILD_PYTHON OR (DEFINED ENV{CI} AND NOT DEFINED DENSA_BUILD_PYTHON)))
  # Asked for, or CI (where a missing test dependency fails instead of leaving its tests out).
  message(FATAL_ERROR "The Python module needs Python 3 with its headers and pybind11 (Debian: "
          "python3-dev pybind11-dev python3-numpy python3-pytest; scripts/install-deps installs "
          "them); found: Python3 ${Python3_FOUND} (${Python3_EXECUTABLE}), pybind11 "
          "${DENSA_PYBIND11_FOUND}. -DDENSA_BUILD_PYTHON=OFF builds without it.")
endif()
option(DENSA_BUILD_PYTHON "Build the Python module (pybind11)" ${DENSA_PYTHON_FOUND})
if(DENSA_BUILD_PYTHON)
  # The static libraries are linked into the module, a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  message(STATUS "Densa Python module: ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
else()
  message(STATUS "Densa Python module: off (Python3 ${Python3_FOUND}, pybind11 ${DENSA_PYBIND11_FOUND})")
endif()


# densa-lammps (apps/lammps): LAMMPS with pair_style densa. On by default when the LAMMPS
# library (Debian liblammps-dev, CMake package LAMMPS) and MPI are found; without it the lammps
# test says NOT RUN (and fails when CI is set: tests/lammps).
find_package(MPI QUIET COMPONENTS CXX)
if(MPI_FOUND)
  find_package(LAMMPS CONFIG QUIET)
endif()
set(DENSA_LAMMPS_FOUND OFF)
if(MPI_FOUND AND LAMMPS_FOUND)
  set(DENSA_LAMMPS_FOUND ON)
endif()
if(DENSA_BUILD_LAMMPS AND NOT DENSA_LAMMPS_FOUND)
  message(FATAL_ERROR "densa-lammps needs the LAMMPS library and MPI (Debian: liblammps-dev "
          "libopenmpi-dev; scripts/install-deps installs them); found: MPI ${MPI_FOUND}, LAMMPS "
          "${LAMMPS_FOUND}. -DDENSA_BUILD_LAMMPS=OFF builds without it.")
endif()
option(DENSA_BUILD_LAMMPS "Build densa-lammps (LAMMPS with Densa's laws)" ${DENSA_LAMMPS_FOUND})
message(STATUS "densa-lammps: ${DENSA_BUILD_LAMMPS} (MPI ${MPI_FOUND}, LAMMPS ${LAMMPS_FOUND} ${LAMMPS_VERSION})")


add_subdirectory(dem)
add_subdirectory(unitcell)
add_subdirectory(fit)
add_subdirectory(apps)
if(DENSA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DENSA_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  enable_testing()  # not include(CTest): a dependency caches BUILD_TESTING=OFF
  include(Catch)
  add_subdirectory(tests)
endif()
