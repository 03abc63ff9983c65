# The Python module's tests: run by ctest (tests/CMakeLists.txt) with PYTHONPATH at the built
# module and DENSA_BIN at the built CLI; by hand:
#   PYTHONPATH=build/python DENSA_BIN=build/apps/densa /usr/bin/python3 -m pytest -q tests/python
import os

import pytest

# Lead as in datasets/materials.toml, given explicitly so that no test depends on the file.
LEAD = dict(material="custom", sigma0_MPa=20.5, m=4.17, E_GPa=16.0, nu=0.44, density=11340.0)


@pytest.fixture(scope="session")
def densa_bin():
    path = os.environ.get("DENSA_BIN")
    assert path and os.access(path, os.X_OK), "DENSA_BIN must name the built densa CLI"
    return path
