"""Hydrostatic square demo (Saitoh & Makino 2013): does the dense square stay square?

    python demos/square.py                   # n = 64 (7168 particles), t = 2, on the CPU (about a minute)
    python demos/square.py --set masses=spacing
    python demos/square.py --device cuda --n 128

Writes demos/output/square_2d/: snapshots, diagnostics.csv, square_shape.png (the particles at t = 0 and at
the end, coloured by phase, and the interface displacement against time) and square_particles.png.
"""

import argparse
import glob
import os
import sys

import numpy as np

from gpusph.errors import UserError
from gpusph.io.snapshot import read_snapshot
from gpusph.render.particles import render_particles
from gpusph.run import build_scene, run_scene


def snapshot_data(path):
    snap = read_snapshot(path)
    data = {"pos": snap["Coordinates"].astype(float), "vel": snap["Velocities"].astype(float),
            "ids": snap["ParticleIDs"].astype(np.int64), "rho": snap["Density"].astype(float)}
    return float(snap["header"]["Time"]), data


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=None)
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--t-end", type=float, default=None)
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/square_2d)")
    args = parser.parse_args(argv)
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", "square_2d")
    try:
        prepared = build_scene("square", 2, args.n, args.settings)  # its info names the dense particles
        summary = run_scene("square", dim=2, n=args.n, backend=args.backend, device=args.device,
                            precision=args.precision, t_end=args.t_end, out=out, snap_every=0.1,
                            settings=args.settings, prepared=prepared)
    except UserError as exc:
        print(f"square demo: error: {exc}", file=sys.stderr)
        return 2
    setup, history = prepared[0], summary["history"]
    m = summary["metrics"]
    n_dense = setup.info["n_dense"]
    first = snapshot_data(sorted(glob.glob(os.path.join(out, "snapshot_*.hdf5")))[0])[1]
    last = summary.particles

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4), constrained_layout=True)
    for ax, data, label in ((axes[0], first, "t = 0"), (axes[1], last, f"t = {summary['time']:.3g}")):
        dense = data["ids"] < n_dense
        ax.plot(data["pos"][~dense, 0], data["pos"][~dense, 1], ".", ms=1.2, color="tab:blue")
        ax.plot(data["pos"][dense, 0], data["pos"][dense, 1], ".", ms=1.2, color="tab:red")
        ax.plot([0.25, 0.75, 0.75, 0.25, 0.25], [0.25, 0.25, 0.75, 0.75, 0.25], "-", color="black", lw=0.6)
        ax.set_aspect("equal")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_title(label, fontsize=9)
    times = np.array([t for t, _ in history])
    for key, style in (("interface_displacement", "o-"), ("interface_normal_shift", "s-"),
                       ("dense_displacement", "^-")):
        axes[2].plot(times, [h[key] for _, h in history], style, ms=3, label=key.replace("_", " "))
    axes[2].set_xlabel("t")
    axes[2].set_ylabel("displacement (box lengths)")
    axes[2].legend(fontsize=7, loc="upper left")
    fill = axes[2].twinx()
    fill.plot(times, [h["corner_fill"] for _, h in history], "k:", label="corner fill (right axis)")
    fill.set_ylim(0, 1.05)
    fill.set_ylabel("corner fill")
    fill.legend(fontsize=7, loc="lower right")
    fig.suptitle(f"Hydrostatic square, {summary['n_particles']} particles (masses = "
                 f"{summary['scene_settings']['masses']}), {summary['backend']}/{summary['device']}/"
                 f"{summary['precision']}: interface moved {m['interface_displacement']:.4f} on average "
                 f"(max {m['interface_displacement_max']:.4f}), corner fill {m['corner_fill']:.2f}", fontsize=10)
    figure = os.path.join(out, "square_shape.png")
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    render = render_particles(last["pos"], last["rho"], os.path.join(out, "square_particles.png"), camera="xy",
                              window_size=(800, 700), h=last["h"])
    print(f"square: interface displacement {m['interface_displacement']:.4f} (max {m['interface_displacement_max']:.4f},"
          f" normal shift {m['interface_normal_shift']:.4f}), dense-phase displacement {m['dense_displacement']:.4f}, "
          f"corner fill {m['corner_fill']:.2f}, v_rms {m['velocity_rms']:.3e}, energy error "
          f"{summary['energy_error']:.1e}; {summary['steps']} steps, {summary['loop_s']:.1f} s")
    print(f"wrote {figure} and {render}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
