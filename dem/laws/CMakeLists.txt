# Law kernels and their registry: header-only, Eigen and <cmath> only.
add_library(densa_laws INTERFACE)
target_include_directories(densa_laws INTERFACE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(densa_laws INTERFACE Eigen3::Eigen)
