# The Python module `densa` (pybind11): the same runs as the command line (apps/runs.hpp), no
# FE generator (so no Gmsh). Built into <build>/python, where the tests import it.
pybind11_add_module(densa_python MODULE NO_EXTRAS module.cpp curve.cpp unitcell.cpp fit.cpp dem.cpp)
set_target_properties(densa_python PROPERTIES OUTPUT_NAME densa
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(densa_python PRIVATE densa_app_runs_fit densa_warnings)

# `cmake --install <build> --component python --prefix "$(python3 -m site --user-base)"`
# installs it into the user's site-packages (Debian 12's Python is externally managed: no pip
# into the system, and the user site needs no root).
execute_process(COMMAND ${Python3_EXECUTABLE} -c
                "import os, site; print(os.path.relpath(site.getusersitepackages(), site.getuserbase()))"
                OUTPUT_VARIABLE DENSA_PYTHON_SITE_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
set(DENSA_PYTHON_INSTALL_DIR ${DENSA_PYTHON_SITE_DIR} CACHE STRING
    "Folder of the Python module, relative to the install prefix")
install(TARGETS densa_python LIBRARY DESTINATION ${DENSA_PYTHON_INSTALL_DIR} COMPONENT python
        EXCLUDE_FROM_ALL)
