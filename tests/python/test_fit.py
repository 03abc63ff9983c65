# A fit round trip: SC isostatic and die curves made by the unit cell with known Harthong
# coefficients, then densa.fit recovers them (the Python side of tests/fit/test_fit.cpp's
# "Per-material fit recovers known coefficients to 4 digits").
import math

import densa
from conftest import LEAD

M = LEAD["m"]
# The published m-formulas (docs/physics.md) for lead, each moved 15-25 % away, and rho0 inside
# the data so that it is identifiable: the fit starts from the published values and must move.
PUBLISHED = dict(a1=0.97 - 0.58 / M, a2=15 / (1 + 3 / M) - 4, a3=15 * (1 - 1 / (2 * M)),
                 b1=1.75 * (1 + 1 / (2 * M)), b2=8.0, rho0=0.52)
TRUTH = dict(a1=PUBLISHED["a1"] * 1.2, a2=PUBLISHED["a2"] * 0.8, a3=PUBLISHED["a3"] * 1.25,
             b1=PUBLISHED["b1"] * 0.85, b2=PUBLISHED["b2"] * 1.15, rho0=0.6)


def synthetic(path):
    c = densa.unitcell(**LEAD, law="harthong", coeffs=TRUTH, lattice="sc", path=path,
                       rho_max=0.97, points=40)
    c.meta.append(("source", "densa.unitcell with known coefficients"))  # a reference needs one
    return c


def test_fit_recovers_known_coefficients():
    curves = [synthetic("isostatic"), synthetic("die")]
    assert curves[0].find_meta("coefficients").startswith("a1=")  # the truth reached the law
    r = densa.fit(curves, mode="per-material", solver="ceres")
    params = r["parameters"]
    for name, truth in TRUTH.items():
        got = params[name]["value"]
        # Noise-free data: 4 digits, as the C++ test (log relative error >= 4).
        assert abs(got - truth) <= 1e-4 * abs(truth), (name, got, truth)
        assert params[name]["identifiable"] and not params[name]["fixed"], name
        assert r["coefficients"][name] == got
    assert params["p"]["fixed"] and params["p"]["value"] == 2.0
    errors = r["error_fitted"]
    assert len(errors) == 2
    for e in errors:
        assert e["points"] > 30 and e["max"] < 1e-6, e
    assert "Harthong law, per-material fit" in r["summary"]
    # The result is a coefficients file: the unit cell takes it back.
    again = densa.unitcell(**LEAD, law="harthong", coeffs=r, path="die", rho_max=0.97, points=40)
    top = curves[1]["szz_MPa"][-1]
    assert math.isclose(again["szz_MPa"][-1], top, rel_tol=1e-5)


def test_fit_intervals_cover_the_truth_with_noise():
    # 0.5 % seeded multiplicative noise on szz: every estimate within three standard errors of
    # the truth (a bound that holds with probability > 0.98 for six parameters; the seed is fixed).
    import numpy as np
    rng = np.random.default_rng(7)
    curves = []
    for path in ("isostatic", "die"):
        c = synthetic(path)
        c.columns["szz_MPa"] = c["szz_MPa"] * np.exp(rng.normal(0.0, 0.005, len(c)))
        curves.append(c)
    r = densa.fit(curves)
    for name, truth in TRUTH.items():
        p = r["parameters"][name]
        assert p["std_error"] is not None and p["std_error"] > 0, name
        assert abs(p["value"] - truth) < 3 * p["std_error"], (name, p, truth)
        assert p["ci_low"] < p["value"] < p["ci_high"]
