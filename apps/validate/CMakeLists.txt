# The validation pipeline (run_validation -> ValidationReport) and its renderer, a library of its
# own so that the tests link it without the command line; in apps/ because it strings all the
# modules together, and the top level of the repository is fixed.
add_library(densa_validate STATIC options.cpp references.cpp pipeline.cpp render.cpp)
target_link_libraries(densa_validate PUBLIC densa_app_common densa_engine densa_fit densa_unitcell
                      densa_io fmt::fmt PRIVATE densa_warnings)
