# The unit cell through Python against the closed-form Storakers SC isostatic curve, derived
# here from docs/physics.md, not from the code under test:
#   F = K(m) sigma0 R*^(1 - 1/(2m)) delta^(1 + 1/(2m)),  K = pi 2^(1 - 3/(2m)) 3^(1 - 1/m) c^(2 + 1/m),
#   c^2 = 1.43 exp(-0.97/m);
# SC cell of edge L around one sphere of radius R: its six neighbours at distance L, so every
# contact has delta = 2R - L and R* = R/2; rho = (4/3 pi R^3) / L^3; the Love-Weber stress of
# the cell is the face force over the face area, s = F / L^2, the same on every axis.
import numpy as np

import densa
from conftest import LEAD

R = 0.15e-3  # the CLI's default radius_mm = 0.15


def storakers_prefactor(m):
    c2 = 1.43 * np.exp(-0.97 / m)
    return np.pi * 2 ** (1 - 3 / (2 * m)) * 3 ** (1 - 1 / m) * c2 ** (1 + 1 / (2 * m))


def test_prefactor_matches_the_documented_values():
    # docs/physics.md: K(4.17) = 12.9845, K(3.33) = 10.7049: our transcription of the formula.
    assert abs(storakers_prefactor(4.17) - 12.9845) < 1e-4
    assert abs(storakers_prefactor(3.33) - 10.7049) < 1e-4


def test_sc_isostatic_storakers_matches_the_closed_form():
    sigma0, m = LEAD["sigma0_MPa"] * 1e6, LEAD["m"]
    c = densa.unitcell(**LEAD, law="storakers", lattice="sc", path="isostatic", rho_max=0.95, points=50)
    rho = c["rho"]
    assert len(c) == 51
    assert rho[0] == np.pi / 6 and abs(rho[-1] - 0.95) < 1e-12
    L = np.cbrt(4.0 / 3.0 * np.pi * R**3 / rho)
    delta = np.maximum(2 * R - L, 0.0)
    force = storakers_prefactor(m) * sigma0 * (R / 2) ** (1 - 1 / (2 * m)) * delta ** (1 + 1 / (2 * m))
    stress_mpa = force / L**2 * 1e-6
    # Both sides evaluate the same closed form in double precision; the largest amplification
    # of rounding is the cancellation in delta = 2R - L at the first point (L/delta ~ 200):
    # ~1e-13 relative. 1e-9 leaves room for that and nothing else.
    for col in ("sxx_MPa", "syy_MPa", "szz_MPa", "p_MPa"):
        np.testing.assert_allclose(c[col], stress_mpa, rtol=1e-9, atol=0.0, err_msg=col)
    np.testing.assert_allclose(c["F_100_N"], force, rtol=1e-9, atol=0.0)
    assert c.find_meta("h_reported") == "delta/2"
    np.testing.assert_allclose(c["h_100_over_R"], delta / 2 / R, rtol=1e-9, atol=1e-15)
    assert stress_mpa[-1] > 10  # the comparison covers a loaded curve (17 MPa at the end), not zeros
    assert c.find_meta("law") == "storakers"
    assert c.find_meta("lattice") == "sc" and c.find_meta("path") == "isostatic"


def test_curve_write_read_round_trip(tmp_path):
    c = densa.unitcell(**LEAD, law="hertz", points=10, rho_max=0.7)
    out = tmp_path / "c.csv"
    densa.write_curve(out, c)
    back = densa.read_curve(out)
    assert back.names == c.names
    for name in c.names:  # 10 significant digits in the file
        np.testing.assert_allclose(back[name], c[name], rtol=1e-9, atol=1e-300)
    assert back.meta == c.meta
    assert not list(tmp_path.glob("*.part"))
