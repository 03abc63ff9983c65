#!/bin/bash
# Densa's Harthong law in LAMMPS on a cluster: a periodic isostatic compaction under MPI.
#   sbatch scripts/slurm/densa-lammps.sbatch            (from the repository root, after a build)
# Edit the resources, the packing and the run below. The packing is made once, on one core
# (densa pack is serial), then densa-lammps runs on every task. Each rank tessellates its own
# atoms; keep at least ~2000 atoms per rank (below that the ghost layer costs more than it
# saves: bench/logs/lammps-2026-12-17.txt).
#SBATCH --job-name=densa-lammps
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --output=densa-lammps-%j.out
set -euo pipefail
export OMP_NUM_THREADS=1

COUNT=${COUNT:-1000000}      # spheres
RADIUS_MM=${RADIUS_MM:-0.1}
DT=${DT:-1.5e-8}             # fixed time step [s]: Densa's adaptive step at the end of a short run
STRAIN=${STRAIN:-1e-5}       # log strain per step of each axis
EVERY=${EVERY:-50}           # steps between tessellations
FRICTION=${FRICTION:-0}      # pair friction (densa compact --friction)
# A job that may outlast --time: add `restart 100000 a.rst b.rst` to the input, and continue
# from the newer file with read_restart in place of read_data (README, "Large runs").
WORK=${WORK:-$SLURM_SUBMIT_DIR/run-$SLURM_JOB_ID}
mkdir -p "$WORK"

build/apps/densa pack --count "$COUNT" --radius-mm "$RADIUS_MM" --polydispersity 0.2 \
    --density 0.5 --periodic --seed 1 --out "$WORK/packing.txt"
steps=$(examples/lammps/packing-to-data "$WORK/packing.txt" "$WORK/packing.data" \
            --strain-per-step "$STRAIN" --rho-max 0.9 | sed 's/.*-var steps //')

# srun starts one densa-lammps per task; the flags are lmp's.
srun build/apps/lammps/densa-lammps -in examples/lammps/in.harthong -log "$WORK/log.lammps" \
    -var data "$WORK/packing.data" -var steps "$steps" -var dt "$DT" \
    -var rate "$(python3 -c "print(-$STRAIN / $DT)")" -var every "$EVERY" -var thermo 1000 \
    -var skin "$(python3 -c "print(0.2 * $RADIUS_MM * 1e-3)")" -var friction "$FRICTION"
