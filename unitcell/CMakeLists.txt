add_library(densa_unitcell STATIC lattice.cpp strain_path.cpp unit_cell.cpp curve_table.cpp)
target_link_libraries(densa_unitcell PUBLIC densa_common densa_io fmt::fmt PRIVATE densa_warnings)

# The FE reference generator: deck, CalculiX run and cache, .dat parser, and the mesh file.
# It links no Gmsh: the mesh is made by the densa-mesh program (apps/CMakeLists.txt), run like
# ccx, so that densa does not load Gmsh's OpenCASCADE/X11/OpenGL stack at every start.
add_library(densa_fe STATIC fe/fe_model.cpp fe/calculix_deck.cpp fe/ccx_run.cpp fe/ccx_dat.cpp
            fe/octant_mesh.cpp fe/process.cpp fe/fe_reference.cpp)
target_link_libraries(densa_fe PUBLIC densa_common densa_io fmt::fmt PRIVATE densa_warnings)

# Gmsh (C++ API, Debian libgmsh-dev) ships no CMake config: wrap it as an imported target.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(Gmsh::gmsh UNKNOWN IMPORTED)
set_target_properties(Gmsh::gmsh PROPERTIES IMPORTED_LOCATION ${GMSH_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${GMSH_INCLUDE_DIR})
add_library(densa_fe_gmsh STATIC fe/gmsh_octant.cpp)
target_link_libraries(densa_fe_gmsh PUBLIC densa_fe PRIVATE Gmsh::gmsh densa_warnings)
