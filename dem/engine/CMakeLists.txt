# The DEM engine: the packer, the stages of a step (neighbours, local density, forces,
# integration, boundary, time step, measurement) and the compaction that runs them.
find_package(OpenMP REQUIRED)
add_library(densa_engine STATIC packer.cpp neighbours.cpp local_density.cpp engine.cpp)
target_link_libraries(densa_engine PUBLIC densa_common densa_io densa_voronoi fmt::fmt
                      PRIVATE OpenMP::OpenMP_CXX densa_warnings)
# sqrt without errno: the same correctly rounded results, but a plain instruction the compiler
# may share (the tangential pass's contact radius is the normal law's own a) and schedule.
target_compile_options(densa_engine PRIVATE -fno-math-errno)
