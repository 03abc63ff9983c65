# fit/: Ceres (autodiff through the unit cell) and NLopt refits of the Harthong coefficients.
add_library(densa_fit STATIC reference_curve.cpp fit.cpp report.cpp)
target_link_libraries(densa_fit PUBLIC densa_unitcell densa_io PRIVATE Ceres::ceres NLopt::nlopt
                      GSL::gsl fmt::fmt nlohmann_json::nlohmann_json densa_warnings)
