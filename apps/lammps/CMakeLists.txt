# densa-lammps: LAMMPS (liblammps) with pair_style densa, Densa's laws through the registry.
add_library(densa_lammps STATIC pair_densa.cpp fix_densa_history.cpp fix_densa_damping.cpp)
target_link_libraries(densa_lammps PUBLIC LAMMPS::lammps densa_app_common densa_voronoi densa_laws densa_common
                      PRIVATE densa_warnings)
# The LAMMPS headers are not ours: no warnings from them.
get_target_property(DENSA_LAMMPS_INCLUDES LAMMPS::lammps INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(densa_lammps SYSTEM PUBLIC ${DENSA_LAMMPS_INCLUDES})

add_executable(densa-lammps main.cpp)
target_link_libraries(densa-lammps PRIVATE densa_lammps densa_warnings)
install(TARGETS densa-lammps RUNTIME DESTINATION bin)
