add_executable(densa_tests
  laws/test_hertz.cpp laws/test_storakers.cpp laws/test_harthong.cpp laws/test_mirror_rule.cpp
  unitcell/test_unit_cell.cpp io/test_curve_file.cpp)
target_link_libraries(densa_tests PRIVATE densa_unitcell densa_io Catch2::Catch2WithMain densa_warnings)
catch_discover_tests(densa_tests)
