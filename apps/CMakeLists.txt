# Option groups and helpers (mesh sizes) shared by the subcommands and the validate pipeline.
add_library(densa_app_common STATIC common_options.cpp run_app.cpp)
target_link_libraries(densa_app_common PUBLIC densa_io CLI11::CLI11 fmt::fmt PRIVATE densa_warnings)
add_subdirectory(validate)
add_subdirectory(calibrate)

# The runs the front ends share (apps/runs.hpp): the CLI's subcommands and the Python module
# fill the same argument structs and build the same curves.
# fit_options alone needs the fit module (Ceres, NLopt): a library of its own.
add_library(densa_app_runs STATIC runs.cpp)
target_link_libraries(densa_app_runs PUBLIC densa_app_common densa_engine densa_unitcell
                      densa_voronoi densa_io fmt::fmt PRIVATE densa_warnings)
add_library(densa_app_runs_fit STATIC runs_fit.cpp)
target_link_libraries(densa_app_runs_fit PUBLIC densa_app_runs densa_fit PRIVATE densa_warnings)

# densa runs every command but those that fit, which it hands to densa-fit (commands.hpp):
# Ceres and NLopt bring 20-odd shared libraries whose loading was two thirds of densa's
# start-up (bench/logs/startup-2026-12-17.txt).
add_executable(densa densa.cpp cmd_unitcell.cpp cmd_fe.cpp cmd_dem.cpp)
target_link_libraries(densa PRIVATE densa_app_runs densa_app_common densa_engine densa_fe
                      densa_unitcell densa_io CLI11::CLI11 fmt::fmt densa_warnings)
add_executable(densa-fit densa_fit.cpp cmd_fit.cpp cmd_validate.cpp cmd_calibrate.cpp)
target_link_libraries(densa-fit PRIVATE densa_calibrate densa_validate densa_app_runs_fit
                      densa_app_common densa_engine densa_fe densa_fit densa_unitcell densa_io
                      CLI11::CLI11 fmt::fmt densa_warnings)
add_dependencies(densa densa-fit)  # building densa gives a working densa fit

# The Gmsh mesher of densa fe-reference, a program of its own (unitcell/fe/densa_mesh.cpp) so
# that densa links no Gmsh; built into this folder and installed next to densa, where
# fe-reference looks for it (/proc/self/exe).
add_executable(densa-mesh ${PROJECT_SOURCE_DIR}/unitcell/fe/densa_mesh.cpp)
target_link_libraries(densa-mesh PRIVATE densa_fe_gmsh densa_fe densa_io densa_warnings)
add_dependencies(densa densa-mesh)  # building densa gives a working fe-reference
install(TARGETS densa densa-fit densa-mesh RUNTIME DESTINATION bin)

if(DENSA_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(DENSA_BUILD_LAMMPS)
  add_subdirectory(lammps)
endif()
