#!/usr/bin/python3
"""densa-lammps against Densa's own engine on the same packings (ctest entry `lammps`).

The reference is an independent computation: `densa compact` (Densa's engine: its neighbour
list, integrator, periodic cell and tessellation), never densa-lammps itself. Both run the
periodic isostatic Harthong compaction of examples/lammps/in.harthong with the same inputs
(fixed time step, strain per step, Cundall damping 0.7, tessellation every 200 steps scaled
with the box in between), on 1 and 2 MPI ranks:

1. A simple cubic block of 64 equal spheres (no rearrangement, so no chaos), with each law of
   the registry that compacts (hertz, storakers, harthong): mean stress within 1e-3 (relative)
   of the engine's for rho 0.54-0.80. Measured (2026-12-17, 1 and 2 ranks alike): 5.9e-4
   (hertz), 1.1e-4 (storakers), 5.6e-5 (harthong). Below rho 0.54 the two codes' step orders
   (LAMMPS's fix deform moves the box at the end of a step, the engine after its integration)
   differ by about one step of strain, a*1e-5 in the overlap: 5e-3 of Hertz's force at rho
   0.529, falling as 1/overlap. Past rho ~0.83 the lattice buckles at a step set by rounding
   and the codes part. A negative control (h = delta instead of delta/2) must miss that
   tolerance tenfold.
2. 300 random polydisperse spheres (seed 3), rho 0.5 -> 0.9: rms relative difference of the
   mean stress over rho 0.6-0.9 within 3 %. Measured on this scene (bench/lammps-compare
   --count 300 --every 200 --seed 3, 2026-12-17): Densa against Densa with every centre moved
   by 1e-9 R 1.18 % rms (the packing's rearrangements amplify rounding-sized differences),
   densa-lammps 1.13 % (1 rank) and 1.11 % (2 ranks), 1.06 % and 1.04 % since the input turns
   the spheres (fix nve/sphere, 2026-12-18); 3 % is 2.5 times that scatter: above it a
   code difference, not the scatter, is the cause. (4000 spheres: 0.3-0.4 %, bench/logs/
   lammps-2026-12-17.txt.)
3. The same 300 spheres with friction (pair_coeff ... friction 0.3; densa compact --friction
   0.3): rms within 0.5 % on 1 and 2 ranks. Measured (2026-12-18): 0.09 % on 1 rank and on 2,
   against 0.094 % for the engine against itself on the packing shaken by 1e-9 R (friction
   holds the packing where the frictionless one rearranges); the frictionless curve is 37 %
   rms away from it, and densa-lammps without rotation (fix nve instead of nve/sphere: no torques turn the
   spheres) 16 %: the negative control must miss the tolerance tenfold.
4. A restart: the frictional run of 3. stopped half way by write_restart and continued by
   read_restart (a new process) follows the uninterrupted run within 5e-4 (relative, every
   thermo point after the restart step) on 1 and 2 ranks: measured 7.8e-5 and 4.4e-5 (the
   atoms and lists come back in another order; friction keeps the packing from amplifying it
   much). Negative control: the same restart with the contact history dropped (max_contacts
   changed, which the pair style warns of) misses by 0.11, the springs and states lost.
5. Bad input stops with a LAMMPS error naming the field.
6. Two Storakers spheres pressed together, drawn back far beyond the neighbour skin (the pair
   leaves LAMMPS's list) and pressed together again, on 1 rank and on 2 (one sphere each): the
   second loading follows the elastic branch of the unloading to 1e-9 of the peak force, with no
   force below the plastic overlap, not the virgin curve a forgotten state would give (the
   engine keeps a departed pair's state alike: tests/dem/test_engine.cpp).

Missing densa-lammps (the build found no liblammps-dev) or mpirun: NOT RUN (exit 77), a
failure when the environment variable CI is set.
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from peers import densa_curve, parse_thermo, read_packing, write_data  # noqa: E402

INPUT = os.path.join(ROOT, "examples", "lammps", "in.harthong")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
DT, STRAIN, EVERY = 1.5e-8, 1e-5, 200
LEAD_DENSITY = 11340.0  # datasets/materials.toml, lead
failures = []


def not_run(why):
    if os.environ.get("CI"):
        print(f"FAILED: missing in CI: {why}; install with scripts/install-deps (lammps liblammps-dev "
              "libopenmpi-dev openmpi-bin) and rebuild")
        sys.exit(1)
    print(f"NOT RUN, the lammps test did not run: {why} (scripts/install-deps installs lammps "
          "liblammps-dev libopenmpi-dev openmpi-bin; with CI set this is a failure)")
    sys.exit(77)


def check(ok, what):
    print(("ok:     " if ok else "FAILED: ") + what, flush=True)
    if not ok:
        failures.append(what)


def densa_compact(densa, packing, out, rho_max, extra=(), law="harthong"):
    cmd = [densa, "compact", "--packing", packing, "--material", "lead", "--law", law,
           "--rho-max", str(rho_max), "--strain-per-step", str(STRAIN), "--fixed-dt", str(DT),
           "--damping", "0.7", "--voronoi-every", str(EVERY), "--no-voronoi-predict", "--no-voronoi-skip",
           "--out", out, *extra]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return densa_curve(out)


def mpirun(exe, ranks, inp, log, args):
    cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), exe, "-in", inp,
           "-log", log, "-screen", "none", *args]
    return subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def lammps(exe, ranks, data, steps, log, extra=(), inp=INPUT):
    return mpirun(exe, ranks, inp, log,
                  ["-var", "data", data, "-var", "steps", str(steps), "-var", "dt", repr(DT),
                   "-var", "rate", repr(-STRAIN / DT), "-var", "every", str(EVERY), "-var", "skin", "2e-5", *extra])


def curve(log, solid):
    t = parse_thermo(log)
    return solid / t[:, 1], t[:, 2]


def rel_diff(ref, rho, p, band):
    sel = (ref["rho"] >= band[0]) & (ref["rho"] <= band[1]) & (ref["p"] > 0)
    return (np.interp(ref["rho"][sel], rho, p) - ref["p"][sel]) / ref["p"][sel]


def steps_to(rho0, rho1):
    return int(math.ceil(math.log(rho1 / rho0) / (3 * STRAIN)))


def lattice(densa, exe, work):
    n, r = 4, 1e-4
    a = 2 * r
    L = n * a
    pts = np.array([((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a, r)
                    for i in range(n) for j in range(n) for k in range(n)])
    packing, data = os.path.join(work, "sc.txt"), os.path.join(work, "sc.data")
    with open(packing, "w") as f:
        f.write(f"# densa packing\n# box: 0 0 0 {L!r} {L!r} {L!r}\n# periodic: 1 1 1\n")
        for row in pts:
            f.write("%.17g %.17g %.17g %.17g\n" % tuple(row))
    write_data(data, [0, 0, 0, L, L, L], pts, LEAD_DENSITY)
    solid = float(np.sum(4 / 3 * math.pi * pts[:, 3] ** 3))
    steps = steps_to(math.pi / 6, 0.85)
    band, tol = (0.54, 0.80), 1e-3
    for law in ("hertz", "storakers", "harthong"):
        ref = densa_compact(densa, packing, os.path.join(work, f"sc-{law}.csv"), 0.85, law=law)
        for ranks in (1, 2):
            log = os.path.join(work, f"sc-{law}-{ranks}.log")
            p = lammps(exe, ranks, data, steps, log, ["-var", "law", law])
            check(p.returncode == 0, f"SC block, {law}, {ranks} rank(s) ran" + ("" if p.returncode == 0 else ": " + p.stdout[-800:]))
            if p.returncode:
                continue
            rel = rel_diff(ref, *curve(log, solid), band)
            check(len(rel) > 20 and np.max(np.abs(rel)) < tol,
                  f"SC block, {law}, {ranks} rank(s): max |p - p_densa| / p_densa = {np.max(np.abs(rel)):.2e} "
                  f"over rho {band[0]}-{band[1]} ({len(rel)} points) < {tol:g}")
    # Negative control: another law setting must be seen.
    log = os.path.join(work, "sc-wrong.log")
    p = lammps(exe, 1, data, steps, log, ["-var", "coeff_extra", "h_convention delta"])
    if p.returncode == 0:
        rel = rel_diff(ref, *curve(log, solid), band)
        check(np.max(np.abs(rel)) > 10 * tol,
              f"negative control (h = delta): max difference {np.max(np.abs(rel)):.2e} > {10 * tol:g}")
    else:
        check(False, "negative control ran: " + p.stdout[-800:])


def p300(work):
    """The 300 random spheres random_packing packs: packing and data files, solid volume, and the
    steps from the packing's density to rho 0.9."""
    packing, data = os.path.join(work, "p300.txt"), os.path.join(work, "p300.data")
    box, d = read_packing(packing)
    solid = float(np.sum(4 / 3 * math.pi * d[:, 3] ** 3))
    return packing, data, solid, steps_to(solid / np.prod(np.subtract(box[3:], box[:3])), 0.9)


def random_packing(densa, exe, work):
    packing = os.path.join(work, "p300.txt")
    subprocess.run([densa, "pack", "--count", "300", "--radius-mm", "0.1", "--polydispersity", "0.2",
                    "--density", "0.5", "--periodic", "--seed", "3", "--out", packing],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    packing, data, solid, steps = p300(work)
    write_data(data, *read_packing(packing), LEAD_DENSITY)
    ref = densa_compact(densa, packing, os.path.join(work, "p300.csv"), 0.9)
    band, tol = (0.6, 0.9), 0.03
    for ranks in (1, 2):
        log = os.path.join(work, f"p300-{ranks}.log")
        p = lammps(exe, ranks, data, steps, log)
        check(p.returncode == 0, f"300 random spheres on {ranks} rank(s) ran" + ("" if p.returncode == 0 else ": " + p.stdout[-800:]))
        if p.returncode:
            continue
        rel = rel_diff(ref, *curve(log, solid), band)
        rms = float(np.sqrt(np.mean(rel ** 2)))
        check(len(rel) > 40 and rms < tol,
              f"300 random spheres, {ranks} rank(s): rms (p - p_densa) / p_densa = {100 * rms:.2f} % over "
              f"rho {band[0]}-{band[1]} ({len(rel)} points) < {100 * tol:g} %")


def friction(densa, exe, work):
    packing, data, solid, steps = p300(work)
    ref = densa_compact(densa, packing, os.path.join(work, "p300-mu.csv"), 0.9, extra=["--friction", "0.3"])
    frictionless = densa_curve(os.path.join(work, "p300.csv"))  # random_packing's
    band, tol = (0.6, 0.9), 0.005

    def rms(rho, p):
        rel = rel_diff(ref, rho, p, band)
        return float(np.sqrt(np.mean(rel ** 2))), len(rel)

    away, _ = rms(frictionless["rho"], frictionless["p"])
    check(away > 0.2, f"friction matters in this scene: the frictionless curve is {100 * away:.0f} % rms away")
    for ranks in (1, 2):
        log = os.path.join(work, f"p300-mu-{ranks}.log")
        p = lammps(exe, ranks, data, steps, log, ["-var", "friction", "0.3"])
        check(p.returncode == 0, f"300 random spheres, friction 0.3, {ranks} rank(s) ran" +
              ("" if p.returncode == 0 else ": " + p.stdout[-800:]))
        if p.returncode:
            continue
        r, n = rms(*curve(log, solid))
        check(n > 40 and r < tol, f"300 random spheres, friction 0.3, {ranks} rank(s): rms (p - p_densa) / p_densa "
              f"= {100 * r:.2f} % over rho {band[0]}-{band[1]} ({n} points) < {100 * tol:g} %")
    # Negative control: the spheres not turning (fix nve) must be seen.
    inp = os.path.join(work, "in.nve")
    with open(INPUT) as f:
        text = f.read()
    check("all nve/sphere" in text, "the input integrates the rotation (fix nve/sphere)")
    with open(inp, "w") as f:
        f.write(text.replace("all nve/sphere", "all nve"))
    log = os.path.join(work, "p300-mu-nve.log")
    p = lammps(exe, 1, data, steps, log, ["-var", "friction", "0.3"], inp=inp)
    if p.returncode == 0:
        r, _ = rms(*curve(log, solid))
        check(r > 10 * tol, f"negative control (no rotation): {100 * r:.1f} % rms > {1000 * tol:g} %")
    else:
        check(False, "negative control ran: " + p.stdout[-800:])


def restart(exe, work):
    _, data, _, steps = p300(work)
    half, more, tol = (steps // 2) // 100 * 100, 3000, 5e-4
    with open(INPUT) as f:
        text = f.read()
    inputs = {"first": text + "write_restart ${restart}\n",
              "again": text.replace("read_data       ${data}", "read_restart    ${restart}")}
    inputs["dropped"] = inputs["again"].replace("pair_style      densa ${law} every ${every}",
                                                "pair_style      densa ${law} every ${every} max_contacts 25")
    check(inputs["again"] != text and inputs["dropped"] != inputs["again"], "the restart inputs differ from in.harthong")
    for name, body in inputs.items():
        with open(os.path.join(work, f"in.{name}"), "w") as f:
            f.write(body)
    for ranks in (1, 2):
        rfile = os.path.join(work, f"half-{ranks}.restart")
        extra = ["-var", "friction", "0.3", "-var", "restart", rfile]
        logs = {k: os.path.join(work, f"restart-{k}-{ranks}.log") for k in ("whole", "first", "again", "dropped")}
        runs = [("whole", half + more, INPUT), ("first", half, os.path.join(work, "in.first")),
                ("again", more, os.path.join(work, "in.again")), ("dropped", more, os.path.join(work, "in.dropped"))]
        ok = True
        for name, n, inp in runs:
            p = lammps(exe, ranks, data, n, logs[name], extra, inp=inp)
            ok = ok and p.returncode == 0
            check(p.returncode == 0, f"restart, {ranks} rank(s): the {name} run ran" +
                  ("" if p.returncode == 0 else ": " + p.stdout[-800:]))
        if not ok:
            continue
        whole = {int(r[0]): r[2] for r in parse_thermo(logs["whole"])}

        def worst(log):
            rel = [abs(r[2] - whole[int(r[0])]) / abs(whole[int(r[0])]) for r in parse_thermo(log)
                   if int(r[0]) > half and int(r[0]) in whole]
            return (max(rel) if rel else float("inf")), len(rel)

        w, n = worst(logs["again"])
        check(n >= 25 and w < tol, f"restart, {ranks} rank(s): largest |p - p_whole| / p_whole = {w:.1e} over "
              f"{n} thermo points after step {half} < {tol:g}")
        with open(logs["again"]) as f:
            check("Resetting peratom fix info from restart file" in f.read(), "the contact history came back")
        w, _ = worst(logs["dropped"])
        check(w > 100 * tol, f"negative control (history dropped): {w:.2f} > {100 * tol:g}")


def bad_input(exe, work):
    data = os.path.join(work, "sc.data")
    cases = [
        ("unknown law", ["-var", "law", "foo"], "unknown law 'foo'"),
        ("missing material", ["-var", "material", "unobtainium"], "unobtainium"),
        ("harthong without the tessellation", ["-var", "every", "0"], "every = 0"),
        ("unknown pair_coeff keyword", ["-var", "coeff_extra", "sigma0 3"], "unknown keyword 'sigma0'"),
        ("negative friction", ["-var", "friction", "-0.1"], "friction = -0.1 is outside the allowed range [0, 2]"),
    ]
    for what, extra, needle in cases:
        log = os.path.join(work, "bad.log")
        cmd = [exe, "-in", INPUT, "-log", log, "-screen", "none", "-var", "data", data, "-var", "steps", "10",
               "-var", "dt", "1e-8", "-var", "rate", "-100", "-var", "skin", "2e-5", *extra]
        p = subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        text = p.stdout + (open(log).read() if os.path.exists(log) else "")
        err = [l for l in text.splitlines() if l.startswith("ERROR")]
        check(p.returncode != 0 and any(needle in l for l in err),
              f"{what}: refused, '{needle}' in: {err[0] if err else '(no ERROR line)'}")
    # Harthong without `every` at all.
    inp = os.path.join(work, "in.noevery")
    with open(INPUT) as f:
        text = f.read().replace("pair_style      densa ${law} every ${every}", "pair_style      densa ${law}")
    with open(inp, "w") as f:
        f.write(text)
    p = subprocess.run([exe, "-in", inp, "-log", "none", "-var", "data", data, "-var", "steps", "10", "-var", "dt",
                        "1e-8", "-var", "rate", "-100", "-var", "skin", "2e-5"],
                       env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    err = [l for l in p.stdout.splitlines() if l.startswith("ERROR")]
    check(p.returncode != 0 and any("give `every K`" in l for l in err),
          f"harthong without every: refused: {err[0] if err else '(no ERROR line)'}")
    # Friction without the ghosts' velocities.
    with open(INPUT) as f:
        text = f.read().replace("comm_modify     vel yes", "comm_modify     vel no")
    with open(inp, "w") as f:
        f.write(text)
    p = subprocess.run([exe, "-in", inp, "-log", "none", "-var", "data", data, "-var", "steps", "10", "-var", "dt",
                        "1e-8", "-var", "rate", "-100", "-var", "skin", "2e-5", "-var", "friction", "0.3"],
                       env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    err = [l for l in p.stdout.splitlines() if l.startswith("ERROR")]
    check(p.returncode != 0 and any("comm_modify vel yes" in l for l in err),
          f"friction without comm_modify vel yes: refused: {err[0] if err else '(no ERROR line)'}")


TWO_SPHERES = """# Two lead spheres of radius R, Storakers's law: the second pressed into the first to an
# overlap delta_max, drawn back far beyond the neighbour skin (LAMMPS rebuilds its list without
# the pair), and pressed in again. Prescribed motion (fix move); the first sphere stays put.
units           si
atom_style      sphere
atom_modify     map array
boundary        p p p
newton          off
processors      ${px} 1 1
region          box block 0 ${L} 0 ${L} 0 ${L}
create_box      1 box
create_atoms    1 single ${x1} ${y} ${y}
create_atoms    1 single ${x2} ${y} ${y}
set             atom * diameter ${D} density 11340
pair_style      densa storakers
pair_coeff      * * material lead
neighbor        ${skin} bin
neigh_modify    delay 0 every 1 check yes
timestep        1e-8
group           second id 2
variable        d equal x[2]-x[1]
variable        f1 equal fx[1]
thermo_style    custom step v_d v_f1
thermo_modify   norm no format float %.17g
thermo          1
fix             push second move linear -${v} 0 0
run             ${n1}
unfix           push
fix             pull second move linear ${v} 0 0
run             ${n2}
unfix           pull
fix             push second move linear -${v} 0 0
run             ${n2}
"""


def two_spheres(exe, work):
    """A pair that separates beyond the skin and comes back takes its state again: a plastic flat
    outlives the separation (docs/physics.md). Each phase is read at the same overlaps (the same
    speed from the same places): pressed in again, the contact must follow the elastic branch it
    was drawn back along (phase 2) to 1e-9 of the peak force, carry no force below the plastic
    overlap delta_p, and stay far below the virgin loading curve (phase 1) that a pair which had
    forgotten its state would follow. On 2 ranks the spheres are on different ranks."""
    R, skin = 1e-4, 2e-6
    L, v, per_step = 40 * R, 0.2, 2e-9  # [m], [m/s], v dt [m]: some 45 steps on the elastic branch
    delta_max, gap0, gap_far = 2e-6, 5e-7, 5 * skin
    n1 = int(round((gap0 + delta_max) / per_step))
    n2 = int(round((gap_far + delta_max) / per_step))
    inp = os.path.join(work, "in.two")
    with open(inp, "w") as f:
        f.write(TWO_SPHERES)
    x1 = L / 2 - R - 0.5 * gap0
    for ranks in (1, 2):
        log = os.path.join(work, f"two-{ranks}.log")
        var = {"L": L, "px": ranks, "x1": x1, "x2": x1 + 2 * R + gap0, "y": L / 2, "D": 2 * R, "skin": skin,
               "v": v, "n1": n1, "n2": n2}
        p = mpirun(exe, ranks, inp, log, [a for k, val in var.items() for a in ("-var", k, repr(val))])
        check(p.returncode == 0, f"two spheres, {ranks} rank(s) ran" + ("" if p.returncode == 0 else ": " + p.stdout[-800:]))
        if p.returncode != 0:
            continue
        runs, on = [], False
        text = open(log).read()
        for line in text.splitlines():
            sp = line.split()
            if sp[:3] == ["Step", "v_d", "v_f1"]:
                runs.append([])
                on = True
            elif line.startswith("Loop time"):
                on = False
            elif on and len(sp) == 3:
                runs[-1].append([float(q) for q in sp])
        if len(runs) != 3:
            check(False, f"two spheres, {ranks} rank(s): three runs in the log, found {len(runs)}")
            continue
        # Overlap delta = 2R - d; the force on the first sphere is -x (pushed away): F = -fx[1].
        ph = [(2 * R - np.array(r)[:, 1], -np.array(r)[:, 2]) for r in runs]
        f_max = ph[0][1].max()
        back = re.findall(r"pair densa: (\d+) contact states taken again", text)
        check(len(back) > 0 and int(back[-1]) >= 1,
              f"two spheres, {ranks} rank(s): the pair left the list and took its state again ({back})")
        # delta_p: where the drawn-back contact's force reached zero.
        d2, f2 = ph[1]
        delta_p = d2[f2 > 0].min()
        check(ph[1][0].min() < -skin and 0.0 < delta_p < delta_max,
              f"two spheres, {ranks} rank(s): drawn back to a gap of {-ph[1][0].min() / skin:.1f} skins; "
              f"delta_p / delta_max = {delta_p / delta_max:.3f}")
        d3, f3 = ph[2]
        on_line = (d3 > delta_p) & (d3 <= delta_max)
        order = np.argsort(d2)
        err = np.abs(f3[on_line] - np.interp(d3[on_line], d2[order], f2[order])).max() / f_max
        check(on_line.sum() > 20 and err < 1e-9,
              f"two spheres, {ranks} rank(s): pressed in again along the elastic branch: largest |F - F_unload| / "
              f"F_max = {err:.1e} over {on_line.sum()} steps < 1e-9")
        below = (d3 > 0) & (d3 < delta_p)
        check(below.sum() > 5 and np.all(f3[below] == 0.0),
              f"two spheres, {ranks} rank(s): no force below delta_p ({below.sum()} steps)")
        d1, f1 = ph[0]
        mid = 0.5 * (delta_p + delta_max)
        virgin, again = np.interp(mid, d1, f1), np.interp(mid, d3, f3)
        check(virgin > 1.5 * again,
              f"two spheres, {ranks} rank(s): a forgotten state would reload on the virgin curve, "
              f"{virgin / f_max:.3f} F_max at (delta_p + delta_max) / 2 against {again / f_max:.3f}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--densa", required=True)
    ap.add_argument("--densa-lammps", default="")
    a = ap.parse_args()
    if not a.densa_lammps or not os.access(a.densa_lammps, os.X_OK):
        not_run("densa-lammps was not built (CMake found no LAMMPS library: Debian liblammps-dev)")
    if not shutil.which("mpirun"):
        not_run("mpirun (Debian openmpi-bin)")
    with tempfile.TemporaryDirectory(prefix="densa-lammps-test-") as work:
        lattice(a.densa, a.densa_lammps, work)
        bad_input(a.densa_lammps, work)
        random_packing(a.densa, a.densa_lammps, work)
        friction(a.densa, a.densa_lammps, work)
        restart(a.densa_lammps, work)
        two_spheres(a.densa_lammps, work)
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all lammps checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
