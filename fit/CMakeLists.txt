# fit/: Ceres and NLopt refits of the Harthong coefficients (issue 4). Nothing is built here yet.
