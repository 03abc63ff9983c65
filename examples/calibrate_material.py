#!/usr/bin/env python3
"""Calibrate the Harthong law of a material on its FE unit-cell curves, with Densa from Python.

Fits the five coefficients and rho0 (densa.fit, Ceres) on the FE references of a material,
prints the fit summary, and plots the references against the unit cell with the fitted and with
the published coefficients (densa.unitcell), with the relative error of each. A few seconds.
The references: the shipped datasets/fe/<material>_sc_isostatic.csv and _sc_die.csv, or, for a
new material, the FE curves `densa calibrate` computed (give its report folder):

    PYTHONPATH=build/python /usr/bin/python3 examples/calibrate_material.py [lead|copper|m2|...] [out.png]
    build/apps/densa calibrate --material custom --name alu --sigma0-MPa 180 --m 4.5 --E-GPa 70 \
        --nu 0.33 --density 2700 --out out/calibrate-alu            # FE included, about 5 minutes
    PYTHONPATH=build/python /usr/bin/python3 examples/calibrate_material.py out/calibrate-alu
"""
import pathlib
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import densa  # noqa: E402

ARG = sys.argv[1] if len(sys.argv) > 1 else "lead"
if (pathlib.Path(ARG) / "fe").is_dir():  # a densa calibrate report folder: its FE curves
    files = [next((pathlib.Path(ARG) / "fe").glob(f"*_sc_{path}.csv")) for path in ("isostatic", "die")]
    MATERIAL = files[0].name.split("_sc_")[0]
else:
    MATERIAL = ARG
    FE = pathlib.Path(__file__).resolve().parent.parent / "datasets" / "fe"
    files = [FE / f"{MATERIAL}_sc_{path}.csv" for path in ("isostatic", "die")]
OUT = sys.argv[2] if len(sys.argv) > 2 else f"calibrate_{MATERIAL}.png"

t0 = time.perf_counter()
result = densa.fit(files, mode="per-material", solver="ceres")
print(result["summary"])
for name, p in result["parameters"].items():
    ci = "not identifiable" if not p["identifiable"] else ("fixed" if p["fixed"] else
                                                          f"[{p['ci_low']:.4g}, {p['ci_high']:.4g}]")
    print(f"{name:>5} = {p['value']:.6g}  {ci}")

fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex="col", gridspec_kw={"height_ratios": [3, 1.3]})
for col, f in enumerate(files):
    ref = densa.read_curve(f)
    # The reference's own material and path, from its metadata.
    material = dict(material="custom", sigma0_MPa=float(ref.find_meta("sigma0_MPa")),
                    m=float(ref.find_meta("m")), E_GPa=float(ref.find_meta("E_GPa")),
                    nu=float(ref.find_meta("nu")))
    path = ref.find_meta("path")
    rho_max = float(ref["rho"][-1])
    fitted = densa.unitcell(**material, law="harthong", coeffs=result, lattice="sc", path=path,
                            rho_max=rho_max, points=200)
    published = densa.unitcell(**material, law="harthong", lattice="sc", path=path,
                               rho_max=rho_max, points=200)
    top, bottom = axes[0, col], axes[1, col]
    top.plot(ref["rho"], ref["szz_MPa"], "ko", ms=3, label="FE reference (densa fe-reference)")
    top.plot(fitted["rho"], fitted["szz_MPa"], "C0-", lw=2, label="unit cell, fitted coefficients")
    top.plot(published["rho"], published["szz_MPa"], "C1--", lw=1.5, label="unit cell, published coefficients")
    top.set_yscale("log")
    top.set_ylim(bottom=0.05)
    top.set_ylabel("axial stress szz [MPa]")
    top.set_title(f"{MATERIAL}, SC {path}")
    top.legend(fontsize=8)
    keep = ref["szz_MPa"] > 0.01 * ref["szz_MPa"].max()  # the fit's stress floor
    for c, style, label in ((fitted, "C0-", "fitted"), (published, "C1--", "published")):
        pred = np.interp(ref["rho"][keep], c["rho"], c["szz_MPa"])
        bottom.plot(ref["rho"][keep], 100 * (pred / ref["szz_MPa"][keep] - 1), style, label=label)
    bottom.axhline(0, color="grey", lw=0.8)
    bottom.set_ylim(-45, 45)
    bottom.set_xlabel("relative density")
    bottom.set_ylabel("error [%]")
    bottom.legend(fontsize=8)
fig.tight_layout()
fig.savefig(OUT, dpi=110)
rms = ", ".join(f"{100 * e['rms']:.2f} %" for e in result["error_fitted"])
print(f"fitted rms error per curve: {rms}; -> {OUT} in {time.perf_counter() - t0:.1f} s")
