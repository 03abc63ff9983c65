"""What bench/liggghts-compare and bench/side-by-side share: running a command into a log,
reading a densa packing and a densa compact curve, the LIGGGHTS data file, input and thermo
output of the periodic isostatic Hertz compaction."""
import math
import os
import shutil
import subprocess
import time

import numpy as np


def new_log_path(folder, stem):
    """<folder>/<stem>.txt, or <stem>-2.txt, -3, ... when a log of that name exists: an earlier
    run's log of the same day is kept, not overwritten."""
    path = os.path.join(folder, stem + ".txt")
    k = 2
    while os.path.exists(path):
        path = os.path.join(folder, "%s-%d.txt" % (stem, k))
        k += 1
    return path


def find_exe(path, name):
    """PATH if given and executable, else NAME on PATH; None when neither."""
    exe = path or shutil.which(name)
    if exe and (shutil.which(exe) or os.access(exe, os.X_OK)):
        return exe
    return None


def liggghts_env():
    """The Debian LIGGGHTS is an OpenMPI program: allow it to run as root, one OpenMP thread."""
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                OMP_NUM_THREADS="1")


def run(cmd, log, cwd=None, env=None, cpus=None):
    """Runs cmd, its output to log; returns (exit code, wall seconds). cpus: the processors it
    may use (os.sched_setaffinity in the child before it starts), None for the script's own."""
    pin = (lambda: os.sched_setaffinity(0, cpus)) if cpus else None
    t0 = time.perf_counter()
    with open(log, "w") as f:
        p = subprocess.run(cmd, cwd=cwd, env=env, stdout=f, stderr=subprocess.STDOUT, preexec_fn=pin)
    return p.returncode, time.perf_counter() - t0


def read_packing(path):
    box = None
    for line in open(path):
        if line.startswith("# box:"):
            box = [float(v) for v in line.split()[2:8]]
        if not line.startswith("#"):
            break
    d = np.loadtxt(path, comments="#", ndmin=2)
    return box, d


def write_data(path, box, d, rho_mass):
    with open(path, "w") as f:
        f.write("LIGGGHTS data file: a densa pack packing\n\n%d atoms\n1 atom types\n\n" % len(d))
        for a, n in enumerate("xyz"):
            f.write("%.17g %.17g %slo %shi\n" % (box[a], box[a + 3], n, n))
        f.write("\nAtoms\n\n")
        for i, (x, y, z, r) in enumerate(d):
            f.write("%d 1 %.17g %.17g %.17g %.17g %.17g\n" % (i + 1, 2 * r, rho_mass, x, y, z))


LIGGGHTS_INPUT = """# Periodic isostatic compaction, Hertz, written by bench/{by}
atom_style granular
atom_modify map array
boundary p p p
newton off
communicate single vel yes
units si
hard_particles yes
read_data {data}
neighbor {skin:.6g} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {E:.6g}
fix m2 all property/global poissonsRatio peratomtype {nu:.6g}
fix m3 all property/global coefficientRestitution peratomtypepair 1 {e:.6g}
fix m4 all property/global coefficientFriction peratomtypepair 1 {mu:.6g}
pair_style gran model hertz tangential {tangential} cohesion off
pair_coeff * *
timestep {dt:.10g}
fix integr all nve/sphere
fix shrink all deform 1 x trate {rate:.10g} y trate {rate:.10g} z trate {rate:.10g} remap x
compute pv all pressure thermo_temp virial
compute cn all contact/atom
compute zc all reduce ave c_cn
thermo_style custom step vol c_pv c_pv[1] c_pv[2] c_pv[3] ke c_zc cpu
thermo_modify norm no
thermo {every}
run {steps}
"""


def parse_thermo(log):
    rows, on = [], False
    for line in open(log):
        s = line.split()
        if s[:2] == ["Step", "Volume"]:
            on = True
            continue
        if on:
            if line.startswith("Loop time"):
                break
            try:
                rows.append([float(v) for v in s])
            except ValueError:
                pass
    return np.array(rows)


def densa_curve(path):
    """rho, p [MPa], coordination, step, time, dt from a densa compact CSV."""
    lines = [l for l in open(path) if not l.startswith("#")]
    head = lines[0].strip().split(",")
    d = np.array([[float(v) if v else math.nan for v in l.strip().split(",")] for l in lines[1:]])
    col = {n: i for i, n in enumerate(head)}
    return {k: d[:, col[c]] for k, c in
            [("rho", "rho"), ("p", "p_MPa"), ("z", "coordination"), ("step", "step"),
             ("time", "time_s"), ("dt", "dt_s"), ("ke", "kinetic_J")]}
