# Benchmark programs: print tables, write dated logs into bench/logs/. Not tests.
add_executable(bench_unitcell bench_unitcell.cpp)
target_link_libraries(bench_unitcell PRIVATE densa_unitcell densa_io Ceres::ceres fmt::fmt densa_warnings)
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE densa_dem fmt::fmt densa_warnings)
add_executable(bench_fit bench_fit.cpp)
target_link_libraries(bench_fit PRIVATE densa_fit fmt::fmt densa_warnings)
add_executable(bench_runtime_error bench_runtime_error.cpp)
target_link_libraries(bench_runtime_error PRIVATE densa_dem fmt::fmt densa_warnings)
