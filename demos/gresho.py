"""Gresho-Chan vortex demo: three resolutions, the azimuthal velocity against the exact profile, L1 against n.

    python demos/gresho.py                   # n = 32, 64, 128 on the CPU, t = 1 (about a minute and a half)
    python demos/gresho.py --n 64            # one resolution
    python demos/gresho.py --device cuda --n 64 128 256

Writes demos/output/gresho_2d/ (the snapshots of the finest run), gresho_profiles.png (v_phi(r) and P(r) of the
finest run against the exact solution, and L1(v_phi) against n) and gresho_particles.png.
"""

import argparse
import os
import sys

import numpy as np

from gpusph.analytic import gresho as gresho_solution
from gpusph.errors import UserError
from gpusph.render.particles import render_particles
from gpusph.run import run_scene


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, nargs="+", default=[32, 64, 128])
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--t-end", type=float, default=None)
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output/gresho_2d)")
    args = parser.parse_args(argv)
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output", "gresho_2d")
    results = []
    try:
        for n in sorted(args.n):
            finest = n == max(args.n)
            summary = run_scene("gresho", dim=2, n=n, backend=args.backend, device=args.device,
                                precision=args.precision, t_end=args.t_end, out=out if finest else None,
                                settings=args.settings, progress=finest)
            m = summary["metrics"]
            results.append((n, m["L1_vphi"], summary))
            print(f"Gresho n = {n}: {summary['n_particles']} particles, L1(v_phi) = {m['L1_vphi']:.4f}, "
                  f"L1(P) = {m['L1_pressure']:.4f}, peak v_phi {m['vphi_peak']:.3f}, energy error "
                  f"{summary['energy_error']:.1e}; {summary['steps']} steps in {summary['loop_s']:.1f} s")
    except UserError as exc:
        print(f"gresho demo: error: {exc}", file=sys.stderr)
        return 2
    n_best, l1_best, summary = results[-1]
    data = summary.particles
    pos, vel = data["pos"], data["vel"]
    r, v_phi = gresho_solution.azimuthal_velocity(pos[:, 0], pos[:, 1], vel[:, 0], vel[:, 1], (0.5, 0.5))
    r_ref = np.linspace(0.0, 0.7, 1401)
    p0 = summary["scene_settings"]["p0"]

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.9), constrained_layout=True)
    axes[0].plot(r, v_phi, ".", ms=1, alpha=0.3, color="tab:blue", label=f"gpusph, n = {n_best}")
    axes[0].plot(r_ref, gresho_solution.gresho_velocity(r_ref), "-", color="black", lw=1.3, label="exact (= initial)")
    axes[0].set_xlabel("r")
    axes[0].set_ylabel("v_phi")
    axes[0].set_xlim(0, 0.6)
    axes[0].legend(fontsize=8)
    axes[1].plot(r, data["pressure"], ".", ms=1, alpha=0.3, color="tab:blue")
    axes[1].plot(r_ref, gresho_solution.gresho_pressure(r_ref, p0), "-", color="black", lw=1.3)
    axes[1].set_xlabel("r")
    axes[1].set_ylabel("pressure")
    axes[1].set_xlim(0, 0.6)
    ns = np.array([n for n, _, _ in results], dtype=float)
    l1 = np.array([v for _, v, _ in results])
    axes[2].loglog(ns, l1, "o-", color="tab:blue", label="gpusph")
    if len(ns) > 1:
        axes[2].loglog(ns, l1[0] * (ns / ns[0]) ** -1.0, ":", color="gray", label="~ 1/n")
    axes[2].set_xlabel("n (particles per unit length)")
    axes[2].set_ylabel("L1(v_phi), 0.02 < r < 0.6")
    axes[2].legend(fontsize=8)
    par = summary["parameters"]
    fig.suptitle(f"Gresho-Chan vortex, t = {summary['time']:.3g}, {summary['backend']}/{summary['device']}/"
                 f"{summary['precision']}, alpha = {par['alpha']}, Balsara {'on' if par['balsara'] else 'off'}, "
                 f"{summary['scene_settings']['ic']}: L1(v_phi) = "
                 + ", ".join(f"{v:.3f} (n={n})" for n, v, _ in results), fontsize=10)
    figure = os.path.join(out, "gresho_profiles.png")
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    render = render_particles(pos, data["rho"], os.path.join(out, "gresho_particles.png"), camera="xy",
                              window_size=(800, 700), h=data["h"])
    print(f"wrote {figure} and {render}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
