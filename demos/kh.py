"""Kelvin-Helmholtz demo: the growth of the seeded mode with and without artificial conduction, against the
linear theory, for the smooth McNally et al. (2012) layers and the sharp Agertz et al. (2007) contact.

    python demos/kh.py                          # n = 64, both setups, with and without conduction (CPU)
    python demos/kh.py --interface smooth --n 128
    python demos/kh.py --device cuda --precision f32 --n 256 512

The mode amplitude M(t) (McNally et al. eq. 6-9) is measured every 0.05 (``--snap-every``) in memory (the
run's metric history); writes
demos/output/kh_2d/kh_growth.png (M(t) of every run with 0.01 exp(sigma t) of the linear theory, and the
density of each run at the end), kh_growth.json (the curves and fitted rates) and kh_particles.png (the last
run's particles); ``--snapshots`` also keeps each run's HDF5 snapshots in kh_2d/<setup>_<conduction>_n<N>/.
"""

import argparse
import os
import sys

import numpy as np

from gpusph.analytic import kh as kh_solution
from gpusph.errors import UserError
from gpusph.io.diagnostics import atomic_path, write_json
from gpusph.render.particles import render_particles
from gpusph.run import run_scene



def binned_density(data: dict, bins: int) -> np.ndarray:
    """Mean particle density in bins x bins cells of the unit box (empty cells: the nearest filled one)."""
    cell = np.clip((data["pos"][:, :2] * bins).astype(int), 0, bins - 1)
    flat = cell[:, 1] * bins + cell[:, 0]
    total = np.bincount(flat, weights=data["rho"], minlength=bins * bins)
    count = np.bincount(flat, minlength=bins * bins)
    image = np.where(count > 0, total / np.maximum(count, 1), np.nan).reshape(bins, bins)
    while np.isnan(image).any():  # fill empty cells from their filled neighbours (periodic)
        stack = np.stack([np.roll(image, shift, axis) for shift in (-1, 1) for axis in (0, 1)])
        known = np.isfinite(stack)
        count = known.sum(axis=0)
        filled = np.where(count > 0, np.where(known, stack, 0.0).sum(axis=0) / np.maximum(count, 1), np.nan)
        image = np.where(np.isnan(image), filled, image)
    return image


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", default=[64])
    parser.add_argument("--interface", default="both", choices=("smooth", "sharp", "both"))
    parser.add_argument("--conduction", default="both", choices=("on", "off", "both"))
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--t-end", type=float, default=None)
    parser.add_argument("--snap-every", type=float, default=0.05,
                        help="interval of the mode-amplitude samples (the growth rate's fit points)")
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--snapshots", action="store_true", help="keep every run's snapshots")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/kh_2d)")
    args = parser.parse_args(argv)
    root = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", "kh_2d")
    interfaces = ("smooth", "sharp") if args.interface == "both" else (args.interface,)
    conductions = {"on": (True,), "off": (False,), "both": (False, True)}[args.conduction]
    runs = []
    try:
        os.makedirs(root, exist_ok=True)
        for interface in interfaces:
            for n in args.n:
                for conduction in conductions:
                    name = f"{interface}_{'conduction' if conduction else 'plain'}_n{n}"
                    out = os.path.join(root, name) if args.snapshots else None
                    settings = [f"interface={interface}", f"conduction={conduction}", *args.settings]
                    summary = run_scene("kh", dim=2, n=n, backend=args.backend, device=args.device,
                                        precision=args.precision, t_end=args.t_end, out=out, snap_every=args.snap_every,
                                        settings=settings, progress=False)
                    times = np.array([t for t, _ in summary["history"]])
                    amplitudes = np.array([m["mode_amplitude"] for _, m in summary["history"]])
                    sigma, used = kh_solution.fit_growth_rate(times, amplitudes)
                    runs.append({"name": name, "interface": interface, "n": n, "conduction": conduction,
                                 "times": times, "M": amplitudes, "sigma": sigma, "fit_points": used,
                                 "summary": summary})
                    linear = summary["metrics"]["linear_growth_rate"]
                    print(f"KH {interface:6s} n = {n:4d} conduction {'on ' if conduction else 'off'}: "
                          f"{summary['n_particles']} particles, M(t_end) = {amplitudes[-1]:.4f} (max "
                          f"{amplitudes.max():.4f}), fitted sigma = {sigma:.2f} over {used} snapshots "
                          f"(linear theory {linear:.2f}); energy error {summary['energy_error']:.1e}; "
                          f"{summary['steps']} steps in {summary['loop_s']:.1f} s")
    except UserError as exc:
        print(f"kh demo: error: {exc}", file=sys.stderr)
        return 2

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(5.2 + 3.2 * len(runs), 4.6), constrained_layout=True)
    grid = fig.add_gridspec(1, 1 + len(runs), width_ratios=[1.6] + [1.0] * len(runs))
    growth = fig.add_subplot(grid[0, 0])
    styles = {False: "--", True: "-"}
    for run in runs:
        label = (f"{run['interface']}, n = {run['n']}, conduction {'on' if run['conduction'] else 'off'}: "
                 f"sigma = {run['sigma']:.2f}")
        growth.semilogy(run["times"], run["M"], styles[run["conduction"]], lw=1.3, label=label)
    t_line = np.linspace(0.0, max(r["times"][-1] for r in runs), 200)
    for interface in interfaces:
        sigma = next(r for r in runs if r["interface"] == interface)["summary"]["metrics"]["linear_growth_rate"]
        growth.semilogy(t_line, 0.01 * np.exp(sigma * t_line), ":", color="black", lw=1,
                        label=f"linear theory ({interface}): sigma = {sigma:.2f}")
    growth.set_ylim(5e-4, 0.5)
    growth.set_xlabel("t")
    growth.set_ylabel("mode amplitude M (McNally et al. 2012)")
    growth.legend(fontsize=6.5, loc="upper left")
    for i, run in enumerate(runs):
        ax = fig.add_subplot(grid[0, 1 + i])
        data = run["summary"].particles
        ax.imshow(binned_density(data, min(run["n"], 512)), origin="lower", extent=(0, 1, 0, 1),
                  cmap="viridis", vmin=0.9, vmax=2.1, interpolation="nearest")
        ax.set_aspect("equal")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"{run['interface']}, n = {run['n']}\nconduction {'on' if run['conduction'] else 'off'}, "
                     f"t = {run['summary']['time']:.2g}", fontsize=8)
    first = runs[0]["summary"]
    fig.suptitle(f"Kelvin-Helmholtz, {first['backend']}/{first['device']}/{first['precision']}, kernel "
                 f"{first['parameters']['kernel']}, viscosity switch {first['parameters']['viscosity_switch']}",
                 fontsize=10)
    figure = os.path.join(root, "kh_growth.png")
    with atomic_path(figure) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    write_json(os.path.join(root, "kh_growth.json"), [
        {"name": r["name"], "interface": r["interface"], "n": r["n"], "conduction": r["conduction"],
         "n_particles": r["summary"]["n_particles"], "sigma_fit": r["sigma"], "fit_points": r["fit_points"],
         "linear_growth_rate": r["summary"]["metrics"]["linear_growth_rate"], "t": r["times"].tolist(),
         "M": r["M"].tolist(), "energy_error": r["summary"]["energy_error"], "steps": r["summary"]["steps"],
         "loop_s": r["summary"]["loop_s"], "backend": r["summary"]["backend"], "device": r["summary"]["device"],
         "precision": r["summary"]["precision"], "parameters": r["summary"]["parameters"]} for r in runs])
    last = runs[-1]["summary"].particles
    render = render_particles(last["pos"], last["rho"], os.path.join(root, "kh_particles.png"), camera="xy",
                              window_size=(800, 760), h=last["h"])
    print(f"wrote {figure} and {render}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
