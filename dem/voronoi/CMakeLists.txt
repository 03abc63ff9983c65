# The one CGAL translation unit: power-Voronoi cells and their volume derivatives.
find_package(OpenMP REQUIRED)
add_library(densa_voronoi STATIC voronoi.cpp)
target_link_libraries(densa_voronoi PUBLIC densa_common PRIVATE CGAL::CGAL fmt::fmt OpenMP::OpenMP_CXX)
