# The vocabulary every module shares: plain data with validate(), parameter mixing, name tables.
find_package(Threads REQUIRED)
add_library(densa_common STATIC packing.cpp team.cpp truncated_sphere.cpp)
target_link_libraries(densa_common PUBLIC densa_laws fmt::fmt Threads::Threads PRIVATE densa_warnings)
