"""Noh implosion demo: 1D, 2D and 3D against the exact solution (post-shock density 4, 16, 64).

    python demos/noh.py                      # all three dimensions at the default resolutions (a few minutes)
    python demos/noh.py --dim 2 --n 100      # one of them
    python demos/noh.py --device cuda --dim 3 --n 48

Writes demos/output/noh_<dim>d/ per dimension (snapshots, diagnostics.csv, noh_particles.png) and
demos/output/noh_profiles.png: density and radial velocity against r, with the exact solution, per dimension.
"""

import argparse
import os
import sys

import numpy as np

from gpusph.analytic import noh as noh_solution
from gpusph.errors import UserError
from gpusph.render.particles import render_particles
from gpusph.run import run_scene


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dim", type=int, nargs="+", default=[1, 2, 3], choices=(1, 2, 3))
    parser.add_argument("--n", type=int, default=None, help="resolution (default: the scene's, per dimension)")
    parser.add_argument("--backend", default=None, choices=("warp", "taichi"))
    parser.add_argument("--device", default=None, choices=("cpu", "cuda"))
    parser.add_argument("--precision", default="f64", choices=("f32", "f64"))
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="output directory (default demos/output)")
    args = parser.parse_args(argv)
    base = args.out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "output")
    runs = []
    try:
        for dim in args.dim:
            out = os.path.join(base, f"noh_{dim}d")
            summary = run_scene("noh", dim=dim, n=args.n, backend=args.backend, device=args.device,
                                precision=args.precision, out=out, settings=args.settings)
            m = summary["metrics"]
            data = summary.particles
            runs.append((dim, summary, data))
            print(f"Noh {dim}D: {summary['n_particles']} particles (n = {summary['n']}), post-shock density "
                  f"{m['post_shock_density']:.3f} vs {m['post_shock_density_exact']:.0f} "
                  f"({100 * m['post_shock_density_error']:+.1f}%), shock radius {m['shock_radius']:.4f} vs "
                  f"{m['shock_radius_exact']:.4f} ({100 * m['shock_radius_error']:+.1f}%), energy error "
                  f"{summary['energy_error']:.1e}; {summary['steps']} steps, {summary['loop_s']:.1f} s")
            if dim == 3:
                slab = np.abs(data["pos"][:, 2]) < 1.0 / summary["n"]
                shown, values = data["pos"][slab], data["rho"][slab]
            else:
                shown, values = data["pos"], data["rho"]
            render_particles(shown, values, os.path.join(out, "noh_particles.png"), camera="xy",
                             window_size=(800, 700) if dim > 1 else (1000, 400), point_size=3 if dim > 1 else 5)
    except UserError as exc:
        print(f"noh demo: error: {exc}", file=sys.stderr)
        return 2

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(runs), figsize=(4.6 * len(runs), 6.4), constrained_layout=True, squeeze=False)
    for column, (dim, summary, data) in enumerate(runs):
        t, gamma = summary["time"], summary["parameters"]["gamma"]
        s, m = summary["scene_settings"], summary["metrics"]
        pos = data["pos"][:, :dim]
        r = np.sqrt(np.sum(pos * pos, axis=1))
        v_r = np.sum(pos * data["vel"][:, :dim], axis=1) / np.maximum(r, 1e-300)
        r_ref = np.linspace(1e-4, 0.6, 1500)
        rho_ref, v_ref, _ = noh_solution.noh_solution(r_ref, t, gamma, dim, 1.0, s["v0"])
        r_s = m["shock_radius_exact"]
        for row, (values, ref, label) in enumerate(((data["rho"], rho_ref, "density"), (v_r, v_ref, "radial velocity"))):
            ax = axes[row, column]
            ax.plot(r, values, ".", ms=1.5 if dim > 1 else 3, alpha=0.4 if dim > 1 else 0.8, color="tab:blue",
                    label="gpusph")
            ax.plot(r_ref, ref, "-", color="black", lw=1.2, label="exact")
            ax.axvspan(s["r_in"] * r_s, s["r_out"] * r_s, color="tab:green", alpha=0.1, label="metric region")
            ax.set_xlim(0, 0.6)
            ax.set_xlabel("r")
            ax.set_ylabel(label)
        axes[0, column].set_title(f"{dim}D, {summary['n_particles']} particles: rho_2 = {m['post_shock_density']:.2f} "
                                  f"(exact {m['post_shock_density_exact']:.0f})", fontsize=9)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Noh implosion, t = {runs[0][1]['time']:.3g}, {runs[0][1]['backend']}/{runs[0][1]['device']}/"
                 f"{runs[0][1]['precision']}", fontsize=10)
    os.makedirs(base, exist_ok=True)
    figure = os.path.join(base, "noh_profiles.png")
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    print(f"wrote {figure} and the particle renders in {base}/noh_<dim>d/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
