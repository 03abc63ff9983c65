# The DEM engine: the packer, the stages of a step (neighbours, local density, forces,
# integration, boundary, time step, measurement) and the compaction that runs them.
find_package(OpenMP REQUIRED)
add_library(densa_engine STATIC packer.cpp neighbours.cpp local_density.cpp engine.cpp)
target_link_libraries(densa_engine PUBLIC densa_common densa_io densa_voronoi fmt::fmt
                      PRIVATE OpenMP::OpenMP_CXX densa_warnings)
