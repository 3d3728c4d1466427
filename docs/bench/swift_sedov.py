"""SWIFT on gpusph's own Sedov 3D particles, measured with gpusph's own metric (for same-day timings).

Initial conditions: ``build_scene("sedov", 3, n)``'s glass and blast, taken after gpusph's first density pass
(Taichi, CPU, f64): the same positions (shifted from [-1/2, 1/2)^3 into [0, 1)^3), masses and internal energies
(u after the first density pass, sum m u = 1 + background), and gpusph's converged h as SWIFT's h
(gpusph's h is the kernel's support radius H; SWIFT's is H / kernel_gamma, 1.825742 for the cubic spline in 3D).
Parameters: those of SWIFT's examples/HydroTests/SedovBlast_3D/sedov.yml (CFL 0.1, resolution_eta 1.2348,
i.e. 48 neighbours; gamma 5/3 is compiled in), t_end 0.05, snapshots at t = 0.05 only (SWIFT
writes one of the initial state too, outside the step loop, whatever the parameters), statistics every 1e-3.
Run: ``swift --hydro --limiter --threads=2 params.yml``.

Reported per run (one JSON line): steps and particle updates from SWIFT's timesteps.txt (step 0, the
initialisation, excluded and reported as init_step0_s), loop_s (the sum of the steps' wall-clock times),
total_wall_s (the swift process, start-up and I/O included), and the scene's own ``compare`` on SWIFT's last
snapshot (shock radius, peak density, L1 density; energy_error: sum m (v^2/2 + u) against the scene's initial
energy E + background), energy_error_vs_ic (against the IC file's sum m u) and energy_error_stats (SWIFT's
statistics.txt, last row against its first).

Build recipe (SWIFT commit 8a8f0d794430c7654396230f04b4b815936fe8a5, 2026-07-16; GCC 12.2.0, Debian 12;
apt-get install libhdf5-dev libgsl-dev libfftw3-dev libtool autoconf automake):

    git --git-dir=<mirror of SWIFTSIM/SWIFT> archive 8a8f0d79 | tar -x -C /tmp/swift/src; cd /tmp/swift/src
    ./autogen.sh && ./configure --with-hydro=gadget2 --with-kernel=cubic-spline --disable-mpi \\
        --enable-ipo=no --disable-hand-vec && make -j2      # binary: /tmp/swift/src/swift

(configure chose -O3 -ffast-math -funroll-loops -march=amdfam10 -mavx512vbmi on this AMD EPYC VM.)

Usage: python docs/bench/swift_sedov.py --swift /tmp/swift/src/swift --n 32 [--runs 3] [--out FILE.jsonl]
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import subprocess
import tempfile
import time

import h5py
import numpy as np

from gpusph.run import build_scene
from gpusph.simulation import Simulation

KERNEL_GAMMA = 1.825742  # SWIFT's cubic spline in 3D: support H = kernel_gamma h
T_END = 0.05

PARAMS = f"""\
InternalUnitSystem:
  UnitMass_in_cgs:     1
  UnitLength_in_cgs:   1
  UnitVelocity_in_cgs: 1
  UnitCurrent_in_cgs:  1
  UnitTemp_in_cgs:     1
TimeIntegration:
  time_begin: 0.
  time_end:   {T_END}
  dt_min:     1e-9
  dt_max:     1e-2
Snapshots:
  basename:   sedov
  time_first: {T_END}
  delta_time: {T_END}
Statistics:
  delta_time: 1e-3
SPH:
  resolution_eta: 1.2348
  CFL_condition:  0.1
InitialConditions:
  file_name: ./sedov.hdf5
  periodic:  1
"""


def initial_conditions(n: int):
    """(setup, gpusph's particle data after its first density pass)."""
    setup = build_scene("sedov", 3, n, [])[0]
    sim = Simulation(setup.particles, setup.domain, setup.parameters, backend="taichi", device="cpu",
                     precision="f64")
    return setup, sim.particles()


def write_ic(path: str, data: dict, lower: np.ndarray) -> float:
    """SWIFT's IC file from gpusph's particles; returns its sum m u."""
    n = len(data["mass"])
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs.update({"BoxSize": [1.0, 1.0, 1.0], "NumPart_Total": [n, 0, 0, 0, 0, 0],
                             "NumPart_ThisFile": [n, 0, 0, 0, 0, 0], "NumPart_Total_HighWord": [0] * 6,
                             "MassTable": [0.0] * 6, "Flag_Entropy_ICs": 0, "NumFilesPerSnapshot": 1,
                             "Time": 0.0, "Dimension": 3})
        p = f.create_group("PartType0")
        p["Coordinates"] = np.mod(data["pos"] - lower, 1.0)
        p["Velocities"] = data["vel"].astype(np.float32)
        p["Masses"] = data["mass"].astype(np.float32)
        p["SmoothingLength"] = (data["h"] / KERNEL_GAMMA).astype(np.float32)
        p["InternalEnergy"] = data["internal_energy"].astype(np.float32)
        p["ParticleIDs"] = (data["ids"] + 1).astype(np.uint64)
        return float(np.sum(p["Masses"][:].astype(np.float64) * p["InternalEnergy"][:]))


def read_snapshot(path: str, lower: np.ndarray, gamma: float) -> tuple[dict, float]:
    """The snapshot's particles in gpusph's box coordinates, and its time. u is taken from the entropies
    (u = A rho^(gamma-1) / (gamma-1), SWIFT's own statistics' u): the InternalEnergies field of SWIFT's gadget2
    scheme comes from the last kicked entropy, which is half a step ahead of the snapshot time (the next step's
    first half kick is applied; the velocities are written back to the snapshot time, the energies are not)."""
    with h5py.File(path, "r") as f:
        p = f["PartType0"]
        rho = p["Densities"][:].astype(np.float64)
        data = {"pos": np.mod(p["Coordinates"][:], 1.0) + lower, "vel": p["Velocities"][:].astype(np.float64),
                "mass": p["Masses"][:].astype(np.float64), "rho": rho,
                "internal_energy": p["Entropies"][:].astype(np.float64) * rho ** (gamma - 1.0) / (gamma - 1.0)}
        return data, float(np.ravel(f["Header"].attrs["Time"])[0])


def timesteps(path: str) -> np.ndarray:
    """Rows (step, time, updates, wall-clock ms) of SWIFT's timesteps file, one per step."""
    rows = {}
    for line in open(path):
        if line.strip() and not line.lstrip().startswith("#"):
            c = line.split()
            rows[int(c[0])] = (int(c[0]), float(c[1]), int(c[7]), float(c[12]))
    return np.array([rows[k] for k in sorted(rows)])


def stats_energy_error(path: str) -> float:
    """SWIFT's own energy error: statistics.txt's last row against its first, columns (13)-(16) (kinetic,
    internal, potential, radiated energy)."""
    table = np.loadtxt(path, ndmin=2)
    energy = table[:, 13:17].sum(axis=1)
    return float(energy[-1] / energy[0] - 1.0)


def run_once(swift: str, threads: int, ic_path: str, setup, lower, e_ic: float, keep: str | None) -> dict:
    run_dir = tempfile.mkdtemp(prefix="swift_sedov_")
    try:
        shutil.copy(ic_path, os.path.join(run_dir, "sedov.hdf5"))
        with open(os.path.join(run_dir, "params.yml"), "w") as f:
            f.write(PARAMS)
        start = time.perf_counter()
        with open(os.path.join(run_dir, "swift.log"), "w") as log:
            subprocess.run([swift, "--hydro", "--limiter", f"--threads={threads}", "params.yml"], cwd=run_dir,
                           stdout=log, stderr=subprocess.STDOUT, check=True)
        total_wall = time.perf_counter() - start
        steps = timesteps(os.path.join(run_dir, "timesteps.txt"))
        loop = steps[steps[:, 0] >= 1]
        data, t = read_snapshot(sorted(glob.glob(os.path.join(run_dir, "sedov_*.hdf5")))[-1], lower,
                                setup.parameters.gamma)
        energy = float(np.sum(data["mass"] * (0.5 * np.sum(data["vel"] ** 2, axis=1) + data["internal_energy"])))
        n_part = len(data["mass"])
        updates = int(loop[:, 2].sum())
        result = {"N": n_part, "t_snapshot": t, "t_last_step": float(steps[-1, 1]), "steps": len(loop),
                  "particle_updates": updates, "updates_per_particle": updates / n_part,
                  "loop_s": float(loop[:, 3].sum()) / 1e3, "init_step0_s": float(steps[steps[:, 0] == 0, 3].sum()) / 1e3,
                  "total_wall_s": total_wall, **setup.compare(data, t),
                  "energy_error_vs_ic": energy / e_ic - 1.0,
                  "energy_error_stats": stats_energy_error(os.path.join(run_dir, "statistics.txt"))}
        return result
    finally:
        if keep:
            shutil.copytree(run_dir, keep, dirs_exist_ok=True)
        shutil.rmtree(run_dir, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--swift", required=True, help="the swift binary")
    ap.add_argument("--n", type=int, default=32, help="particles per unit length (gpusph's --n)")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", help="append the JSON lines to this file too")
    ap.add_argument("--keep", help="copy the last run's directory here")
    args = ap.parse_args()

    setup, data = initial_conditions(args.n)
    lower = np.array(setup.domain.lower, dtype=np.float64)
    work = tempfile.mkdtemp(prefix="swift_sedov_ic_")
    try:
        ic_path = os.path.join(work, "sedov.hdf5")
        e_ic = write_ic(ic_path, data, lower)
        for run in range(1, args.runs + 1):
            result = run_once(os.path.abspath(args.swift), args.threads, ic_path, setup, lower, e_ic, args.keep)
            line = json.dumps({"code": "swift", "n": args.n, "run": run, **result}) + "\n"
            print(line, end="", flush=True)
            if args.out:  # one write on an O_APPEND descriptor: a whole line or nothing
                fd = os.open(args.out, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
                try:
                    os.write(fd, line.encode())
                finally:
                    os.close(fd)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
