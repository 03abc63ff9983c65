# The DEM engine: the packer, the stages of a step (neighbours, local density, forces,
# integration, boundary, time step, measurement) and the compaction that runs them.
add_library(densa_engine STATIC packer.cpp neighbours.cpp local_density.cpp engine.cpp tangential_lanes.cpp)
target_link_libraries(densa_engine PUBLIC densa_common densa_io densa_voronoi fmt::fmt PRIVATE densa_warnings)
# OpenMP's SIMD directives only: the threads are the engine's own team (dem/common/team.hpp),
# so no OpenMP runtime is linked.
target_compile_options(densa_engine PRIVATE -fopenmp-simd)
# sqrt without errno: the same correctly rounded results, but a plain instruction the compiler
# may share (the tangential pass's contact radius is the normal law's own a) and schedule.
target_compile_options(densa_engine PRIVATE -fno-math-errno)
# Functions on 64-byte lines: where the linker happened to put the force pass (32 or 48 bytes
# into a line) moved the one-thread bench scene by 4-5 % between builds of the same kernel
# (bench/README.md, "Two threads at 4000").
target_compile_options(densa_engine PRIVATE -falign-functions=64)
# The tangential springs' lanes: without trapping floating point (Densa never unmasks the
# exceptions) the compiler may compute both sides of a pick and choose, which the loop needs to
# become SIMD; without fused multiply-adds its AVX copies round as the SSE2 one and the scalar
# kernel do. Neither changes a bit. Both stay off the rest of the engine: no trapping math on
# engine.cpp made the frictionless bench scene 5 % slower (three alternated pinned runs).
set_source_files_properties(tangential_lanes.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
