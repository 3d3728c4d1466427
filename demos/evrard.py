"""Evrard collapse demo: run the self-gravitating collapse to t = 3, compare with the 1D Lagrangian reference.

    python demos/evrard.py                    # 17,000 particles (n = 32), tree gravity, on the CPU (minutes)
    python demos/evrard.py --device cuda --n 58   # 100,000 particles
    python demos/evrard.py --t-end 0.8        # the collapse up to the bounce only

Writes demos/output/evrard/: snapshots, diagnostics.csv and evrard.png: density, radial velocity and entropy
against r at t = 0.8 with the reference's curves, and the kinetic, thermal and potential energy against time
(the reference's dashed; the energies at the synchronisation points of the individual time steps, where
every particle's potential is current).
"""

import argparse
import csv
import os
import sys

import h5py
import numpy as np

from gpusph.errors import UserError
from gpusph.run import run_scene
from gpusph.scenes.evrard import REFERENCE_TIMES, reference_solution

PROFILE_TIME = 0.8


def read_energies(path, n_particles):
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if int(r["active"]) == n_particles]
    return {key: np.array([float(r[key]) for r in rows]) for key in ("time", "E_kin", "E_int", "E_pot", "E_tot")}


def read_snapshot(path):
    with h5py.File(path, "r") as f:
        part = f["PartType0"]
        return {key: part[key][...].astype(np.float64) for key in ("Coordinates", "Velocities", "Density",
                                                                    "Entropy")}


def snapshot_at(out, names, time):
    """The path of the snapshot written at ``time`` (None if there is none)."""
    for name in names:
        with h5py.File(os.path.join(out, name), "r") as f:
            if abs(float(f["Header"].attrs["Time"]) - time) < 1e-9:
                return os.path.join(out, name)
    return None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=None)
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f32", choices=("f32", "f64"))
    parser.add_argument("--t-end", type=float, default=None)
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/evrard)")
    args = parser.parse_args(argv)
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", "evrard")
    try:
        summary = run_scene("evrard", n=args.n, backend=args.backend, device=args.device, precision=args.precision,
                            out=out, t_end=args.t_end, settings=args.settings)
    except UserError as exc:
        print(f"evrard demo: error: {exc}", file=sys.stderr)
        return 2
    profiles, curve = reference_solution(summary["scene_settings"]["reference_shells"])
    energies = read_energies(os.path.join(out, "diagnostics.csv"), summary["n_particles"])
    history = dict((round(t, 9), m) for t, m in summary["history"])
    snapshot = snapshot_at(out, summary["snapshots"], PROFILE_TIME)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(18, 4), constrained_layout=True)
    if snapshot is not None and PROFILE_TIME in REFERENCE_TIMES:
        data = read_snapshot(snapshot)
        pos, vel = data["Coordinates"], data["Velocities"]
        r = np.linalg.norm(pos, axis=1)
        v_r = np.sum(pos * vel, axis=1) / np.maximum(r, 1e-30)
        ref = profiles[PROFILE_TIME]
        for ax, values, key, label, log in ((axes[0], data["Density"], "rho", "density", True),
                                            (axes[1], v_r, "v_r", "radial velocity", False),
                                            (axes[2], data["Entropy"], "entropy", "entropy A = P / rho^gamma", True)):
            ax.plot(r, values, ".", ms=1, color="tab:blue", alpha=0.3, label="gpusph particles")
            ax.plot(ref["r"], ref[key], "-", lw=1.3, color="black", label="1D reference")
            ax.set_xscale("log")
            if log:
                ax.set_yscale("log")
            ax.set_xlim(0.01, 2.0)
            ax.set_xlabel("r")
            ax.set_ylabel(label)
        metrics = history.get(PROFILE_TIME, {})
        axes[0].set_title(f"t = {PROFILE_TIME}: L1 rho {metrics.get('L1_rho', float('nan')):.3f}, v_r "
                          f"{metrics.get('L1_v_r', float('nan')):.3f}, A {metrics.get('L1_entropy', float('nan')):.3f}",
                          fontsize=9)
        axes[0].legend(loc="lower left", fontsize=7)
    for key, colour in (("E_kin", "tab:red"), ("E_int", "tab:orange"), ("E_pot", "tab:blue"), ("E_tot", "black")):
        axes[3].plot(energies["time"], energies[key], "-", color=colour, label=key)
        axes[3].plot(curve["t"], curve[key.lower()], "--", color=colour, lw=0.8)
    axes[3].set_xlabel("t")
    axes[3].set_ylabel("energy (dashed: 1D reference)")
    axes[3].legend(fontsize=7)
    fig.suptitle(f"Evrard collapse, {summary['n_particles']} particles, gravity {summary['parameters']['gravity']} "
                 f"(theta {summary['parameters']['tree_opening']}), softening "
                 f"{summary['parameters']['softening']:.3g}, {summary['backend']}/{summary['device']}/"
                 f"{summary['precision']}, t = {summary['time']:.3g}: energy error {summary['energy_error']:+.1e} "
                 f"(largest {summary['max_energy_error']:.1e}), {summary['loop_s']:.0f} s", fontsize=10)
    path = os.path.join(out, "evrard.png")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
