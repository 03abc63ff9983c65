# One test file per law (a new law adds its file, nothing here).
file(GLOB DENSA_LAW_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/laws/test_*.cpp)
add_executable(densa_tests ${DENSA_LAW_TESTS}
  unitcell/test_unit_cell.cpp unitcell/test_unit_cell_autodiff.cpp io/test_curve_file.cpp io/test_material_db.cpp apps/test_cli.cpp
  common/test_truncated_sphere.cpp common/test_team.cpp)
target_link_libraries(densa_tests PRIVATE densa_unitcell densa_engine densa_io Catch2::Catch2WithMain Ceres::ceres
                      densa_warnings)
target_compile_definitions(densa_tests PRIVATE DENSA_BIN="$<TARGET_FILE:densa>")
target_include_directories(densa_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/
add_dependencies(densa_tests densa)
catch_discover_tests(densa_tests)

add_executable(densa_fit_tests fit/test_fit.cpp fit/test_reference_curve.cpp fit/test_fit_datasets.cpp)
target_compile_definitions(densa_fit_tests PRIVATE DENSA_DATA_DIR="${PROJECT_SOURCE_DIR}/datasets")
target_include_directories(densa_fit_tests PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(densa_fit_tests PRIVATE densa_fit Ceres::ceres Catch2::Catch2WithMain densa_warnings)
catch_discover_tests(densa_fit_tests)

add_executable(densa_fe_tests fe/test_fe.cpp fe/test_fe_parts.cpp)
target_link_libraries(densa_fe_tests PRIVATE densa_fe Catch2::Catch2WithMain densa_warnings)
target_include_directories(densa_fe_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/dependency.hpp
target_compile_definitions(densa_fe_tests PRIVATE DENSA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                           DENSA_MESH_BIN="$<TARGET_FILE:densa-mesh>")
add_dependencies(densa_fe_tests densa-mesh)
catch_discover_tests(densa_fe_tests TEST_PREFIX "fe:")  # so that ctest -R fe selects them

add_executable(densa_dem_tests dem/test_engine.cpp dem/test_voronoi.cpp dem/test_stability.cpp
               dem/test_integrity.cpp dem/test_dense.cpp dem/test_friction.cpp
               dem/test_press_cycle.cpp dem/test_neighbours.cpp dem/test_tangential_lanes.cpp)
target_link_libraries(densa_dem_tests PRIVATE densa_engine densa_unitcell Catch2::Catch2WithMain densa_warnings)
target_include_directories(densa_dem_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/dem_scenes.hpp
catch_discover_tests(densa_dem_tests)

add_executable(densa_validate_tests validate/test_validate.cpp validate/test_lattice_block.cpp)
target_link_libraries(densa_validate_tests PRIVATE densa_validate Catch2::Catch2WithMain densa_warnings)
catch_discover_tests(densa_validate_tests)

add_executable(densa_calibrate_tests calibrate/test_calibrate.cpp)
target_link_libraries(densa_calibrate_tests PRIVATE densa_calibrate Catch2::Catch2WithMain densa_warnings)
target_include_directories(densa_calibrate_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/dependency.hpp
target_compile_definitions(densa_calibrate_tests PRIVATE DENSA_MESH_BIN="$<TARGET_FILE:densa-mesh>")
add_dependencies(densa_calibrate_tests densa-mesh)
catch_discover_tests(densa_calibrate_tests)

# The Python module's tests (tests/python, pytest), run by the interpreter the module was built
# for, with the module and the densa CLI of this build. One ctest entry; scripts/test prints
# pytest's closing line ("N passed in T s") from the ctest log.
if(DENSA_BUILD_PYTHON)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
                  RESULT_VARIABLE DENSA_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(DENSA_PYTEST_MISSING AND DEFINED ENV{CI})
    message(FATAL_ERROR "CI is set and ${Python3_EXECUTABLE} lacks numpy or pytest, which the "
            "Python tests need (Debian: python3-numpy python3-pytest; scripts/install-deps)")
  endif()
  if(DENSA_PYTEST_MISSING)
    message(WARNING "${Python3_EXECUTABLE} lacks numpy or pytest: the Python tests will say NOT RUN")
    add_test(NAME python COMMAND ${Python3_EXECUTABLE} -c
             "print('NOT RUN: the Python tests need numpy and pytest (python3-numpy python3-pytest)'); raise SystemExit(77)")
    set_tests_properties(python PROPERTIES SKIP_RETURN_CODE 77)
  else()
    add_test(NAME python
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    # The exit code decides; a skipped or expected-to-fail test is a failure too (none is).
    set_tests_properties(python PROPERTIES
      ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:densa_python>;DENSA_BIN=$<TARGET_FILE:densa>;PYTHONDONTWRITEBYTECODE=1"
      FAIL_REGULAR_EXPRESSION "[0-9]+ (failed|errors?|skipped|xfailed|xpassed)"
      TIMEOUT 300)
  endif()
endif()

# densa-lammps (apps/lammps) against the engine; NOT RUN without liblammps-dev (fails in CI).
add_subdirectory(lammps)
