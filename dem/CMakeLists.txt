# dem/ holds the discrete-element model's parts, one folder = one namespace = one target each,
# listed from the ground floor up (docs/architecture.md):
#   common/   densa_common   densa:: (inline densa::common): errors, material, law options and
#                            parameter mixing, loading path, name tables, periodic cell,
#                            packing data, deterministic thread chunks
#   laws/     densa_laws     densa::laws: the contact-law kernels and their registry
#   io/       densa_io       densa::io: every file Densa reads or writes
#   voronoi/  densa_voronoi  densa::voronoi: power cells (the one CGAL file)
#   engine/   densa_engine   densa::engine: the packer and the staged DEM engine
# unitcell/ and fit/ use common, laws and io, never voronoi or engine.
add_subdirectory(laws)
add_subdirectory(common)
add_subdirectory(io)
add_subdirectory(voronoi)
add_subdirectory(engine)
