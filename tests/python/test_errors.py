# Densa's errors as Python exceptions with Densa's messages.
import pytest

import densa
from conftest import LEAD


def test_the_exception_classes():
    assert issubclass(densa.InputError, ValueError)
    assert issubclass(densa.SimulationError, RuntimeError)


def test_bad_material_names_the_field():
    with pytest.raises(densa.InputError, match=r"nu = 0\.6.*outside the allowed range \(-1, 0\.5\)"):
        densa.unitcell(material="lead", nu=0.6)
    with pytest.raises(densa.InputError, match="unknown material 'unobtainium'"):
        densa.unitcell(material="unobtainium")
    with pytest.raises(densa.InputError, match="--material custom needs all of"):
        densa.unitcell(material="custom", sigma0_MPa=100)


def test_bad_law_and_options():
    with pytest.raises(densa.InputError, match=r"--law: unknown law 'coulomb' \(allowed: hertz, storakers, harthong, hooke\)"):
        densa.unitcell(law="coulomb")
    with pytest.raises(densa.InputError, match=r"--lattice: unknown value 'hcp' \(allowed: sc, bcc, fcc\)"):
        densa.unitcell(lattice="hcp")
    with pytest.raises(densa.InputError, match=r"rho-max = 0.5 is outside the allowed range \(0.523599, 1\)"):
        densa.unitcell(rho_max=0.5)
    with pytest.raises(densa.InputError, match="coefficients.a2 is missing or not a number"):
        densa.unitcell(coeffs={"a1": 1.0})
    with pytest.raises(densa.InputError, match="--fit: unknown value 'all'"):
        densa.fit([], mode="all")


def test_python_side_errors():
    with pytest.raises(TypeError, match="unexpected keyword arguments: rhomax"):
        densa.unitcell(rhomax=0.9)
    with pytest.raises(TypeError, match="points= expects an integer"):
        densa.unitcell(points=2.5)
    with pytest.raises(densa.InputError, match="packing dict: missing 'radii'"):
        densa.compact({"centres": [[0, 0, 0]]})
    with pytest.raises(densa.InputError, match="cannot open the packing file"):
        densa.compact("/nonexistent/p.txt")


def test_an_unstable_run_raises_simulation_error():
    # Two spheres pressed together with a fixed time step far above the stable one.
    p = {"centres": [[0.25e-3, 0.5e-3, 0.5e-3], [0.55e-3, 0.5e-3, 0.5e-3]], "radii": [0.15e-3, 0.15e-3],
         "lo": [0, 0, 0], "hi": [0.8e-3, 1e-3, 1e-3]}
    with pytest.raises(densa.SimulationError):
        densa.compact(p, **LEAD, law="hertz", rho_max=0.3, fixed_dt=1e-3, strain_per_step=1e-3)
