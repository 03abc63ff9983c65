# Power-Voronoi cells and their volume derivatives: two backends, each the one translation unit
# of its library (voro.cpp: voro++, voronoi.cpp: CGAL), held against each other by the tests.
find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VORO_LIBRARY NAMES libvoro++.a voro++ REQUIRED)
add_library(densa_voronoi STATIC voronoi.cpp voro.cpp)
target_include_directories(densa_voronoi SYSTEM PRIVATE ${VORO_INCLUDE_DIR})
target_link_libraries(densa_voronoi PUBLIC densa_common PRIVATE CGAL::CGAL fmt::fmt ${VORO_LIBRARY})
