# Option groups and helpers (mesh sizes) shared by the subcommands and the validate pipeline.
add_library(densa_app_common STATIC common_options.cpp)
target_link_libraries(densa_app_common PUBLIC densa_io CLI11::CLI11 fmt::fmt PRIVATE densa_warnings)
add_subdirectory(validate)
add_subdirectory(calibrate)

# The runs the front ends share (apps/runs.hpp): the CLI's subcommands and the Python module
# fill the same argument structs and build the same curves.
add_library(densa_app_runs STATIC runs.cpp)
target_link_libraries(densa_app_runs PUBLIC densa_app_common densa_engine densa_fit densa_unitcell
                      densa_voronoi densa_io fmt::fmt PRIVATE densa_warnings)

add_executable(densa densa.cpp cmd_unitcell.cpp cmd_fit.cpp cmd_fe.cpp cmd_dem.cpp cmd_validate.cpp cmd_calibrate.cpp)
target_link_libraries(densa PRIVATE densa_calibrate densa_validate densa_app_runs densa_app_common densa_engine densa_fe densa_fit
                      densa_unitcell densa_io CLI11::CLI11 fmt::fmt densa_warnings)

# The Gmsh mesher of densa fe-reference, a program of its own (unitcell/fe/densa_mesh.cpp) so
# that densa links no Gmsh; built into this folder and installed next to densa, where
# fe-reference looks for it (/proc/self/exe).
add_executable(densa-mesh ${PROJECT_SOURCE_DIR}/unitcell/fe/densa_mesh.cpp)
target_link_libraries(densa-mesh PRIVATE densa_fe_gmsh densa_fe densa_io densa_warnings)
add_dependencies(densa densa-mesh)  # building densa gives a working fe-reference
install(TARGETS densa densa-mesh RUNTIME DESTINATION bin)

if(DENSA_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(DENSA_BUILD_LAMMPS)
  add_subdirectory(lammps)
endif()
