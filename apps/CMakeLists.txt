add_executable(densa densa.cpp common_options.cpp cmd_unitcell.cpp cmd_fit.cpp cmd_fe.cpp cmd_dem.cpp cmd_validate.cpp)
target_link_libraries(densa PRIVATE densa_dem densa_fe densa_fit densa_unitcell densa_io CLI11::CLI11 fmt::fmt densa_warnings)
