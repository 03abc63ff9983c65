# The vocabulary every module shares: plain data with validate(), parameter mixing, name tables.
add_library(densa_common STATIC packing.cpp truncated_sphere.cpp)
target_link_libraries(densa_common PUBLIC densa_laws fmt::fmt PRIVATE densa_warnings)
