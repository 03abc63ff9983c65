add_executable(densa_tests
  laws/test_hertz.cpp laws/test_storakers.cpp laws/test_harthong.cpp laws/test_mirror_rule.cpp
  unitcell/test_unit_cell.cpp unitcell/test_unit_cell_autodiff.cpp io/test_curve_file.cpp apps/test_cli.cpp)
target_link_libraries(densa_tests PRIVATE densa_unitcell densa_io Catch2::Catch2WithMain Ceres::ceres densa_warnings)
target_compile_definitions(densa_tests PRIVATE DENSA_BIN="$<TARGET_FILE:densa>")
add_dependencies(densa_tests densa)
catch_discover_tests(densa_tests)

add_executable(densa_fit_tests fit/test_fit.cpp fit/test_reference_curve.cpp fit/test_fit_datasets.cpp)
target_compile_definitions(densa_fit_tests PRIVATE DENSA_DATA_DIR="${PROJECT_SOURCE_DIR}/datasets")
target_include_directories(densa_fit_tests PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(densa_fit_tests PRIVATE densa_fit Ceres::ceres Catch2::Catch2WithMain densa_warnings)
catch_discover_tests(densa_fit_tests)

add_executable(densa_fe_tests fe/test_fe.cpp)
target_link_libraries(densa_fe_tests PRIVATE densa_fe Catch2::Catch2WithMain densa_warnings)
target_include_directories(densa_fe_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # support/dependency.hpp
target_compile_definitions(densa_fe_tests PRIVATE DENSA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
catch_discover_tests(densa_fe_tests)

add_executable(densa_dem_tests dem/test_engine.cpp dem/test_voronoi.cpp dem/test_stability.cpp)
target_link_libraries(densa_dem_tests PRIVATE densa_dem densa_unitcell Catch2::Catch2WithMain densa_warnings)
catch_discover_tests(densa_dem_tests)
