# The one io layer: curves, materials, coefficients, packings, VTK, checkpoints, provenance,
# plots; every file written atomically (.part, then rename).
add_library(densa_io STATIC text_file.cpp curve_file.cpp material_db.cpp plot.cpp coeffs_file.cpp provenance.cpp
            checkpoint.cpp packing_file.cpp vtk.cpp)
add_dependencies(densa_io densa_version)
target_link_libraries(densa_io PUBLIC densa_common fmt::fmt PRIVATE tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json densa_warnings)
