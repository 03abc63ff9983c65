#!/usr/bin/env python3
"""Strain-rate sweep of a DEM compaction with Densa from Python.

Packs 32 spheres (R = 0.15 mm, 1 mm box, six walls), compacts the packing isostatically with
the Harthong law (lead, published coefficients) to rho 0.90 at four strains per step (2e-6,
the CLI's default, to 1e-3), and plots the mean stress against the density for each rate, and
the stress at rho = 0.80 against the strain rate: flat while the compaction is quasi-static,
rising once inertia carries load (1e-3 per step here). About 3 s on one core (2.4 s measured,
most of it the default rate's 115 000 steps).

    PYTHONPATH=build/python /usr/bin/python3 examples/dem_strain_rate_sweep.py [out.png]
"""
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import densa  # noqa: E402

OUT = sys.argv[1] if len(sys.argv) > 1 else "dem_strain_rate_sweep.png"
STRAINS_PER_STEP = [2e-6, 2e-5, 2e-4, 1e-3]  # 2e-6: the CLI default (quasi-static)
RHO_AT = 0.80
RHO_MAX = 0.90

t0 = time.perf_counter()
packing = densa.pack(count=32, radius_mm=0.15, box_mm=(1, 1, 1), seed=1)
print(f"packing: {len(packing['radii'])} spheres, density {packing['density']:.3f}")

curves = {}
for eps in STRAINS_PER_STEP:
    t = time.perf_counter()
    curves[eps] = densa.compact(packing, material="lead", law="harthong", path="isostatic",
                                rho_max=RHO_MAX, strain_per_step=eps)
    c = curves[eps]
    print(f"strain per step {eps:.0e}: {len(c)} points, {c.find_meta('steps')} steps, "
          f"{time.perf_counter() - t:.1f} s, {c.find_meta('result')}")

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
stress_at, rate_at = [], []
for eps, c in curves.items():
    rho, p = c["rho"], c["p_MPa"]
    # The strain rate in 1/s: the strain per step over the (adaptive) time step at that point.
    rate = eps / np.interp(RHO_AT, rho, c["dt_s"])
    left.plot(rho, p, label=f"{eps:.0e} per step ({rate:.3g} /s)")
    stress_at.append(np.interp(RHO_AT, rho, p))
    rate_at.append(rate)
left.axvline(RHO_AT, color="grey", lw=0.8, ls=":")
left.set_xlabel("relative density")
left.set_ylabel("mean Love-Weber stress p [MPa]")
left.set_yscale("log")
left.set_ylim(bottom=0.1)
left.set_title("DEM isostatic compaction, 32 lead spheres, Harthong law")
left.legend(fontsize=8)

right.plot(rate_at, stress_at, "o-")
for eps, x, y in zip(STRAINS_PER_STEP, rate_at, stress_at):
    right.annotate(f"{eps:.0e}/step", (x, y), textcoords="offset points", xytext=(5, 5), fontsize=8)
right.set_xscale("log")
right.set_xlabel("strain rate [1/s]")
right.set_ylabel(f"p at rho = {RHO_AT:.2f} [MPa]")
right.set_title(f"Mean stress at rho = {RHO_AT:.2f} against the strain rate")
fig.tight_layout()
fig.savefig(OUT, dpi=110)
print(f"-> {OUT} in {time.perf_counter() - t0:.1f} s")
