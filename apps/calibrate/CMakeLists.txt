# densa calibrate's pipeline (run_calibration -> CalibrationReport) and its report, a library of
# its own so that the tests link it without the command line; it strings the FE, the fit and
# validate's checks together.
add_library(densa_calibrate STATIC calibrate.cpp report.cpp)
target_link_libraries(densa_calibrate PUBLIC densa_validate densa_fe densa_fit densa_engine densa_io
                      fmt::fmt PRIVATE densa_warnings)
find_package(Threads REQUIRED)
target_link_libraries(densa_calibrate PRIVATE Threads::Threads)
