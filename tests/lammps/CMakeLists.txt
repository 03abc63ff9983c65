# densa-lammps against Densa's engine (tests/lammps/test_lammps.py): one ctest entry. Without
# densa-lammps (no liblammps-dev at configure time) it says NOT RUN, and fails when CI is set.
set(DENSA_LAMMPS_TEST_PYTHON /usr/bin/python3)
if(NOT EXISTS ${DENSA_LAMMPS_TEST_PYTHON})
  set(DENSA_LAMMPS_TEST_PYTHON ${Python3_EXECUTABLE})
endif()
if(DENSA_BUILD_LAMMPS)
  set(DENSA_LAMMPS_EXE $<TARGET_FILE:densa-lammps>)
else()
  set(DENSA_LAMMPS_EXE "")
endif()
add_test(NAME lammps
         COMMAND ${DENSA_LAMMPS_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_lammps.py
                 --densa $<TARGET_FILE:densa> --densa-lammps "${DENSA_LAMMPS_EXE}")
# Exit 77: NOT RUN (never in CI: the script fails there instead). Runs 2 MPI ranks.
set_tests_properties(lammps PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 PROCESSORS 2
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
