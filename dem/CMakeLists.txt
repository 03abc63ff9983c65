# Law kernels: header-only, Eigen and <cmath> only. unitcell/, fit/ and the engine link it.
add_library(densa_laws INTERFACE)
target_include_directories(densa_laws INTERFACE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(densa_laws INTERFACE Eigen3::Eigen)

# Materials, parameter mixing, the periodic cell: plain data shared by unitcell/ and dem/.
add_library(densa_model INTERFACE)
target_link_libraries(densa_model INTERFACE densa_laws fmt::fmt)

# The one io layer: curve files, materials, coefficients, plots.
add_library(densa_io STATIC io/curve_file.cpp io/material_db.cpp io/plot.cpp
            io/coeffs_file.cpp io/provenance.cpp io/checkpoint.cpp)
add_dependencies(densa_io densa_version)
target_link_libraries(densa_io PUBLIC densa_model fmt::fmt PRIVATE tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json densa_warnings)

# The one CGAL translation unit: power-Voronoi cells.
find_package(OpenMP REQUIRED)
add_library(densa_voronoi STATIC voronoi.cpp)
target_link_libraries(densa_voronoi PUBLIC Eigen3::Eigen densa_laws PRIVATE CGAL::CGAL fmt::fmt
                      OpenMP::OpenMP_CXX)

# The DEM engine: packings, contact detection, integration, measurement.
add_library(densa_dem STATIC packing.cpp neighbours.cpp local_density.cpp engine.cpp
            io/packing_file.cpp io/vtk.cpp)
target_link_libraries(densa_dem PUBLIC densa_model densa_io densa_voronoi fmt::fmt PRIVATE OpenMP::OpenMP_CXX densa_warnings)
