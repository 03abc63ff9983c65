add_library(densa_unitcell STATIC lattice.cpp strain_path.cpp unit_cell.cpp curve_table.cpp)
target_link_libraries(densa_unitcell PUBLIC densa_model densa_io fmt::fmt PRIVATE densa_warnings)
