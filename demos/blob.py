"""Blob test demo (Agertz et al. 2007): how fast does a dense cloud in a Mach 2.7 wind lose its mass?

    python demos/blob.py                          # n = 6 (66,673 particles), t = 4 tau_KH, CPU, f64 (2-4 min)
    python demos/blob.py --compare-conduction     # the same with and without artificial conduction (Price 2008)
    python demos/blob.py --set mach=10            # the Mach 10 case of Springel's lecture notes
    python demos/blob.py --device cuda --precision f32 --n 16 --compare-conduction   # 1.3M particles

The measured surviving fractions and run times are in docs/results.md, "Blob" (the value at t = 0 is below 1:
see gpusph/scenes/blob.py).

Each run writes its snapshots (every 0.1 tau_KH) and diagnostics.csv to demos/output/blob_3d/standard/ (or
.../conduction/); the demo writes demos/output/blob_3d/blob_mass.png (Agertz's surviving cloud fraction,
gas with rho > 0.64 rho_cloud and T < 0.9 T_ambient, against t / tau_KH, and the cloud's mean velocity over the
wind's), blob_slices.png (density in the slab |x - x_cloud| < one ambient spacing at 0, 1, 2, 3 tau_KH) and
blob_particles.png (a pyvista render of the same slab at the end of the first run), and prints the surviving
fractions at 1, 2, 3, 4 tau_KH.
"""

import argparse
import glob
import os
import sys
import time

import numpy as np

from gpusph.errors import UserError
from gpusph.io.snapshot import read_snapshot
from gpusph.render.particles import render_particles
from gpusph.run import build_scene, run_scene

MARK_TIMES = (1.0, 2.0, 3.0, 4.0)  # in tau_KH: the printed numbers


def snapshot_data(path):
    snap = read_snapshot(path)
    data = {"pos": snap["Coordinates"].astype(float), "vel": snap["Velocities"].astype(float),
            "ids": snap["ParticleIDs"].astype(np.int64), "rho": snap["Density"].astype(float),
            "mass": snap["Masses"].astype(float), "internal_energy": snap["InternalEnergy"].astype(float)}
    return float(snap["header"]["Time"]), data


def run_one(label, args, settings, out):
    prepared = build_scene("blob", 3, args.n, settings)  # built first: its tau_KH sets the snapshot times
    setup = prepared[0]
    started = time.perf_counter()
    summary = run_scene("blob", dim=3, n=args.n, backend=args.backend, device=args.device,
                        precision=args.precision, out=out, settings=settings,
                        snap_every=args.snap_every_kh * setup.info["tau_kh"], prepared=prepared)
    wall = time.perf_counter() - started
    return {"label": label, "summary": summary, "setup": setup, "history": summary["history"], "wall": wall,
            "out": out}


def value_at(history, t_kh, key="surviving_fraction"):
    """The metric at the snapshot nearest to t_kh tau_KH (snapshots fall on multiples of 0.1 tau_KH)."""
    times = np.array([m["t_over_tau_kh"] for _, m in history])
    k = int(np.argmin(np.abs(times - t_kh)))
    return history[k][1][key] if abs(times[k] - t_kh) < 1e-6 else None


def slab(data, setup):
    """Particles with |x - x_cloud| < one ambient spacing (a slice through the cloud's centre)."""
    info = setup.info
    return np.abs(data["pos"][:, 0] - info["centre"][0]) < info["spacing_ambient"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=None, help="cloud particles per cloud radius (default 6)")
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--t-end-kh", type=float, default=4.0,
                        help="end time in units of tau_KH (default 4, as the scene and Agertz fig. 6)")
    parser.add_argument("--snap-every-kh", type=float, default=0.1,
                        help="time between snapshots in units of tau_KH (default 0.1)")
    parser.add_argument("--compare-conduction", action="store_true",
                        help="run with and without artificial conduction (Price 2008) and plot both")
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/blob_3d)")
    args = parser.parse_args(argv)
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", "blob_3d")
    os.makedirs(out, exist_ok=True)
    base = [s for s in args.settings if not s.replace(" ", "").startswith("conduction=")]
    base.append(f"t_end_kh={args.t_end_kh}")
    if args.compare_conduction:
        variants = [("standard", base + ["conduction=false"]), ("conduction", base + ["conduction=true"])]
    else:
        wants = any(s.replace(" ", "").lower() in ("conduction=true", "conduction=on", "conduction=yes")
                    for s in args.settings)
        variants = [("conduction" if wants else "standard", base + [f"conduction={str(wants).lower()}"])]
    runs = []
    try:
        for label, settings in variants:
            runs.append(run_one(label, args, settings, os.path.join(out, label)))
    except UserError as exc:
        print(f"blob demo: error: {exc}", file=sys.stderr)
        return 2

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = runs[0]
    info = first["setup"].info
    summary = first["summary"]
    styles = {"standard": "tab:blue", "conduction": "tab:red"}
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), constrained_layout=True)
    for run in runs:
        times = [m["t_over_tau_kh"] for _, m in run["history"]]
        colour = styles[run["label"]]
        name = "standard SPH" if run["label"] == "standard" else "with conduction (alpha_u = " \
            f"{run['summary']['parameters']['alpha_u']:g})"
        axes[0].plot(times, [m["surviving_fraction"] for _, m in run["history"]], "o-", ms=3, color=colour,
                     label=f"{name}: over initial cloud mass")
        axes[0].plot(times, [m["surviving_fraction_relative"] for _, m in run["history"]], "--", color=colour,
                     label=f"{name}: over its t = 0 value")
        axes[1].plot(times, [m["cloud_velocity"] for _, m in run["history"]], "o-", ms=3, color=colour, label=name)
    axes[0].set_xlabel("t / tau_KH")
    axes[0].set_ylabel("surviving cloud fraction (rho > 0.64 rho_cl, T < 0.9 T_amb)")
    axes[0].set_ylim(0, 1.25)
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("t / tau_KH")
    axes[1].set_ylabel("cloud particles' mean v_z / v_wind")
    axes[1].legend(fontsize=7)
    fig.suptitle(f"Blob test (Agertz et al. 2007), chi = {summary['scene_settings']['chi']:g}, Mach "
                 f"{summary['scene_settings']['mach']:g}: {summary['n_particles']} particles ({info['n_cloud']} in "
                 f"the cloud, n = {info['n_effective']:.2f} per radius), {summary['backend']}/{summary['device']}/"
                 f"{summary['precision']}; tau_KH = {info['tau_kh']:.3f}", fontsize=10)
    figure = os.path.join(out, "blob_mass.png")
    fig.savefig(figure, dpi=110)
    plt.close(fig)

    # density slices through the cloud's centre at 0, 1, 2, 3, 4 tau_KH, one row per run
    picks = [t for t in (0.0, 1.0, 2.0, 3.0, 4.0) if t <= args.t_end_kh + 1e-9]
    fig, axes = plt.subplots(len(runs), len(picks), figsize=(3.2 * len(picks), 1.5 * len(runs) + 0.8),
                             constrained_layout=True, squeeze=False)
    for row, run in enumerate(runs):
        paths = sorted(glob.glob(os.path.join(run["out"], "snapshot_*.hdf5")))
        times = np.array([m["t_over_tau_kh"] for _, m in run["history"]])
        for col, t_kh in enumerate(picks):
            t, data = snapshot_data(paths[int(np.argmin(np.abs(times - t_kh)))])
            sel = slab(data, run["setup"])
            ax = axes[row, col]
            image = ax.scatter(data["pos"][sel, 2], data["pos"][sel, 1], c=np.log10(data["rho"][sel]), s=4,
                               cmap="viridis", vmin=-0.3, vmax=1.5)
            ax.set_aspect("equal")
            ax.set_xlim(0, run["setup"].domain.size[2])
            ax.set_ylim(0, run["setup"].domain.size[1])
            ax.set_title(f"{run['label']}: t = {t / run['setup'].info['tau_kh']:.1f} tau_KH", fontsize=8)
            ax.tick_params(labelsize=6)
    fig.colorbar(image, ax=axes, label="log10 density", shrink=0.8)
    slices = os.path.join(out, "blob_slices.png")
    fig.savefig(slices, dpi=110)
    plt.close(fig)

    # the render: the slab at the end of the first (standard) run
    t_last, data = snapshot_data(sorted(glob.glob(os.path.join(first["out"], "snapshot_*.hdf5")))[-1])
    sel = slab(data, first["setup"])
    view = np.stack([data["pos"][sel, 2], data["pos"][sel, 1], np.zeros(int(sel.sum()))], axis=1)
    render = render_particles(view, np.log10(data["rho"][sel]), os.path.join(out, "blob_particles.png"),
                              label="log10 density", camera="xy", window_size=(1200, 520), point_size=4,
                              clim=(-0.3, 1.5))

    for run in runs:
        s = run["summary"]
        marks = ", ".join(f"{t:g}: {v:.3f}" for t in MARK_TIMES
                          if (v := value_at(run["history"], t)) is not None)
        relative = ", ".join(f"{t:g}: {v:.3f}" for t in MARK_TIMES
                             if (v := value_at(run["history"], t, "surviving_fraction_relative")) is not None)
        velocity = ", ".join(f"{t:g}: {v:.3f}" for t in MARK_TIMES
                             if (v := value_at(run["history"], t, "cloud_velocity")) is not None)
        print(f"blob {run['label']}: {s['n_particles']} particles ({run['setup'].info['n_cloud']} cloud), "
              f"{s['steps']} steps, loop {s['loop_s']:.1f} s, run {run['wall']:.1f} s, energy error "
              f"{s['energy_error']:.1e}")
        print(f"  surviving fraction at t/tau_KH = {marks} (t = 0: {run['history'][0][1]['surviving_fraction']:.3f})")
        print(f"  relative to t = 0: {relative}; cloud v_z / v_wind: {velocity}")
    print(f"wrote {figure}, {slices} and {render}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
